"""Starting a sandboxed process, from the grader's side: the files it runs (the inside's,
loaded by path), its import path, its environment, the settings it applies to itself and
what it must not see; and the probe, a process confined as a run would be, that finds what
this machine does not let the sandbox apply.

Both of the sandbox's paths (:mod:`autograder.sandbox.platform`) start here: the confined
one (Linux) and the portable one, whose gaps :func:`confinement_gaps` names too.
"""

from __future__ import annotations

import importlib.util
import json
import os
import site
import subprocess
import sys
import tempfile
from collections.abc import Iterable
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path

from autograder.authoring.assignment import Limits
from autograder.sandbox.ending import KILL_GRACE_S, UID_BASE
from autograder.sandbox.platform import FORCE_VARIABLE, this_platform
from autograder.storage import cache_dir

INSIDE = Path(__file__).with_name("inside")
HARNESS = INSIDE / "harness.py"
CODEC = INSIDE / "codec.py"
KERNEL = INSIDE / "kernel.py"
CONFINE = INSIDE / "confine.py"
"""What runs inside is loaded by path, never imported (the grader's packages are blocked
there); the grader imports the codec only when values come back, so that starting the
children never waits for sympy to import here."""
GRADER_PACKAGES = ("reference", "autograder", "assignment", "templates")  # also the wheel's
BLOCKED = (*GRADER_PACKAGES, "graspgrade")
"""What student code may not import (the harness is told, in its settings)."""
FILE_LIMIT_BYTES = 64 * 1024 * 1024
STARTED = b"\x1e"
"""What a script's run writes into its results channel as its student code starts: an error
that says the file could not be read or parsed is believed only from a run without it (the
code that ran can write into the channel too, and would make its hand-in "not gradable")."""


@lru_cache(maxsize=1)
def sandbox_path() -> list[str]:
    """The installed packages' folders, put on the child's ``sys.path`` by hand.

    The child runs with ``-S`` (no site-packages processing, so no .pth files and no
    editable-install finders); an import hook blocks the grader's own packages, and where
    the system allows, their files are hidden from the child altogether (``confine.py``).
    """
    folders = [*site.getsitepackages(), site.getusersitepackages()]
    return [f for f in dict.fromkeys(folders) if os.path.isdir(f)]


def secret_paths() -> list[str]:
    """What student code must not read: the grader's packages wherever they are (where this
    process imports them from: the whole checkout, when they come from one; and any copy in
    the folders on the sandbox's path), its cache with the reference answers, and
    ``$GRASPGRADE_HIDE``."""
    paths = []
    for package in GRADER_PACKAGES:
        spec = importlib.util.find_spec(package)
        for folder in map(Path, spec.submodule_search_locations or ()) if spec else ():
            checkout = folder.parent / "pyproject.toml"
            if checkout.is_file() and "graspgrade" in checkout.read_text(encoding="utf-8"):
                paths.append(str(folder.parent))
            paths.append(str(folder))
        paths += [str(Path(site) / package) for site in sandbox_path()
                  if (Path(site) / package).is_dir()]
    paths.append(str(cache_dir()))
    paths += [p for p in os.environ.get("GRASPGRADE_HIDE", "").split(os.pathsep) if p]
    return list(dict.fromkeys(paths))


@contextmanager
def hidden_too(paths: list[str]):
    """Within the block, student code is kept from ``paths`` as from ``$GRASPGRADE_HIDE``
    (a grading job's own files); the variable is as it was afterwards, so that a command
    run in-process (a test) leaves no path behind for the next."""
    before = os.environ.get("GRASPGRADE_HIDE")
    os.environ["GRASPGRADE_HIDE"] = os.pathsep.join(dict.fromkeys(
        [*filter(None, (before or "").split(os.pathsep)), *paths]))
    try:
        yield
    finally:
        if before is None:
            del os.environ["GRASPGRADE_HIDE"]
        else:
            os.environ["GRASPGRADE_HIDE"] = before


def sandbox_environment(work: Path, tmp: Path) -> dict[str, str]:
    env = {
        "PATH": "/usr/local/bin:/usr/bin:/bin",
        "HOME": str(work),
        "TMPDIR": str(tmp),
        "LANG": "C.UTF-8",
        "LC_ALL": "C.UTF-8",
        "PYTHONIOENCODING": "utf-8",
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONHASHSEED": "0",
        "MPLBACKEND": "Agg",
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
    }
    if this_platform().portable:  # the student's own machine: what its Python may need
        env.update({"PATH": os.environ.get("PATH", env["PATH"]), "TEMP": str(tmp),
                    "TMP": str(tmp), "USERPROFILE": str(work)})
    for keep in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE",  # needed by numpy on some CPUs
                 "SYSTEMROOT", "WINDIR"):  # needed by Python on Windows
        if keep in os.environ:
            env[keep] = os.environ[keep]
    return env


def _portable_gaps() -> list[str]:
    """What the portable path never applies, one line each (the resource limits it may not
    have are found by the probe: :func:`confinement_gaps`)."""
    platform = this_platform()
    why = f"{FORCE_VARIABLE}=1" if platform.forced else "not on this platform"
    gaps = [f"{layer} ({why})" for layer in (
        "a user of its own", "a cap on its processes", "network isolation",
        "a private process tree", "hidden grader files", "dying with the grader")]
    if platform.taskkill:
        gaps.append("ending processes cut loose from its process tree (taskkill /T finds "
                    "descendants through their parents only)")
    elif platform.grouping in ("session", "group"):
        gaps.append("ending processes that leave its process group (only that group is "
                    "killed)")
    else:
        gaps.append("ending the processes it starts (this platform has no process groups: "
                    "only its own process is killed)")
    return gaps


def confinement() -> dict:
    """What ``confine.py`` needs from the grader: where it is, what to hide, what to make
    private (the temporary folders every run would otherwise share)."""
    private = ["/tmp", tempfile.gettempdir(), "/dev/shm", "/var/tmp"]
    return {"module": str(CONFINE), "hide": secret_paths(), "uid_base": UID_BASE,
            "private": [p for p in dict.fromkeys(private) if os.path.isdir(p)]}


SUBMODULES = {"matplotlib": ("matplotlib.pyplot",), "mpl_toolkits": ("mpl_toolkits.mplot3d",),
              "scipy": ("scipy.spatial",)}
"""What a script's run imports of a package besides the package itself, before the
student's code, when an assignment lets its code import it: the submodules that cost a run
the most to import (pyplot about 1 s of CPU with its font list, ``scipy.spatial`` 0.6 s;
the packages themselves load few of their own)."""


def preloads(packages: Iterable[str]) -> tuple[str, ...]:
    """The modules a script's run imports before the student's code, when it may import
    ``packages``: a fork server once for all its runs, a fresh run for itself, so that a
    run finds the same modules loaded either way (what it may import does not depend on
    them: ``inside/harness.py``)."""
    return tuple(m for p in packages for m in (p, *SUBMODULES.get(p, ())))


def sandbox_config(limits: Limits, seconds: float) -> dict:
    """The settings every sandboxed process applies to itself (see ``inside/harness.py``):
    memory and file-size limits, a CPU-time backstop a little past ``seconds``, the import
    path, what it must not import, the codec, the path it is on, and (on the confined path)
    the confinement."""
    portable = this_platform().portable
    return {
        "memory_bytes": limits.memory_mb * 1024 * 1024,
        "file_bytes": FILE_LIMIT_BYTES,
        "cpu_seconds": int(seconds + 2 * KILL_GRACE_S) + 1,
        "path": sandbox_path(),
        "codec": str(CODEC),
        "blocked": list(BLOCKED),
        "packages": list(limits.packages),
        "answer_names": list(limits.answer_names),
        "started": STARTED.decode(),
        "portable": portable,
        **({} if portable else {"confine": confinement()}),
    }


def confinement_gaps(limits: Limits) -> tuple[str, ...]:
    """What confinement the sandbox cannot apply on this machine, found by confining a
    process as a run would be, one that never runs student code (for the note ``grade``,
    ``batch`` and ``gradescope`` print: what a run reports of itself is never believed).
    On the portable path, the probe finds the resource limits the platform refuses, and
    :func:`_portable_gaps` adds what that path never applies."""
    with tempfile.TemporaryDirectory(prefix="graspgrade-probe-") as scratch:
        work, tmp = Path(scratch) / "work", Path(scratch) / "tmp"
        work.mkdir()
        tmp.mkdir()
        config = sandbox_config(limits, limits.time_s)
        try:
            done = subprocess.run([sys.executable, "-I", "-S", str(HARNESS), "--probe",
                                   json.dumps(config)], cwd=work, env=sandbox_environment(
                                       work, tmp), stdin=subprocess.DEVNULL,
                                  capture_output=True, timeout=30, check=True)
            gaps = json.loads(done.stdout)
            found = tuple(str(gap)[:300] for gap in gaps[:10])
        except (subprocess.SubprocessError, ValueError, TypeError) as exc:
            found = (f"a sandboxed process could not even be confined ({exc})",)
    return found + tuple(_portable_gaps()) if config["portable"] else found
