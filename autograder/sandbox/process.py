"""A sandboxed process, from the grader's side: what it starts with (the child's files, the
import path, the environment, what to hide), what this machine lets the sandbox confine,
and how a run's processes are ended, whatever they did to themselves.

Both of the sandbox's paths (``capabilities``) start here: the confined one (Linux) and the
portable one, whose runs are grouped and ended with what the platform has, and whose gaps
:func:`confinement_gaps` names too.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import site
import subprocess
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path
from typing import Any

from autograder.assignment import Limits
from autograder.sandbox.capabilities import FORCE_VARIABLE, this_platform
from autograder.storage import cache_dir

CHILD = Path(__file__).with_name("child.py")
CODEC = Path(__file__).parents[1] / "codec.py"
CONFINE = Path(__file__).with_name("confine.py")
"""The child loads the codec by path; the grader imports it only when values come back, so
that starting the children never waits for sympy to import here."""
GRADER_PACKAGES = ("reference", "autograder", "assignment", "templates")  # also the wheel's
KILL_GRACE_S = 3.0
FILE_LIMIT_BYTES = 64 * 1024 * 1024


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


def _processes() -> dict[int, tuple[int, int, int, str]]:
    """Every process in view: pid -> (parent pid, process group, uid, state)."""
    found = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:  # (status, not the folder's owner: that is root once a process changed user)
            with open(f"/proc/{entry}/status", "rb") as status:
                fields = dict(line.split(b":", 1) for line in status if b":" in line)
            found[int(entry)] = (int(fields[b"PPid"]), int(fields[b"NSpgid"].split()[0]),
                                 int(fields[b"Uid"].split()[0]),
                                 fields[b"State"].split()[0].decode())
        except (OSError, ValueError, KeyError, IndexError):
            continue
    return found


def _of_run(pid: int, processes: dict[int, tuple[int, int, int, str]]) -> set[int]:
    """``pid``, the processes descended from it, those of its process group, and every
    process of the run's own user (``confine.py`` gives a run the uid UID_BASE + the pid it
    started as)."""
    children: dict[int, list[int]] = {}
    for child, (parent, _, _, _) in processes.items():
        children.setdefault(parent, []).append(child)
    found, todo = set(), [pid] if pid in processes else []
    while todo:
        found.add(todo[-1])
        todo += [c for c in children.get(todo.pop(), ()) if c not in found]
    from autograder.sandbox.confine import UID_BASE  # (Linux only: imported on this path)

    own = UID_BASE + pid
    return found | {p for p, (_, group, uid, _) in processes.items()
                    if group == pid or uid == own}


def end_run(pid: int, deadline_s: float = 10.0) -> None:
    """Kill the process ``pid`` started for a run and everything that came of it, and wait
    until they are gone: decided here, whatever the run's processes did to themselves.

    The group kill alone misses a process that moved to a session of its own, and dying
    with its parent misses one that cleared ``PR_SET_PDEATHSIG``.  So the run's processes
    are found from this side (``pid``'s descendants, which include its PID namespace's init
    when it has one, and every process of the run's own user), stopped so that none can fork
    any more (none is killed before all are stopped: a dead parent's children would be
    handed to the system's init, out of the tree), then killed; killing the init takes its
    whole PID namespace down.  On the portable path, :func:`_end_portable` instead.
    """
    if this_platform().portable:
        _end_portable(pid)
        return
    victims: set[int] = set()
    for _ in range(100):  # stopped processes cannot fork: this ends
        found = {p for p in _of_run(pid, _processes()) if p not in victims}
        if not found:
            break
        for victim in found:
            try:
                os.kill(victim, signal.SIGSTOP)
            except OSError:
                pass
        victims |= found
    for victim in victims:
        try:
            os.kill(victim, signal.SIGKILL)
        except OSError:
            pass
    stop = time.monotonic() + deadline_s
    while time.monotonic() < stop:
        processes = _processes()
        if all(processes.get(v, (0, 0, 0, "Z"))[3] in "ZX" for v in victims):
            return
        time.sleep(0.01)


def new_process_group() -> dict[str, Any]:
    """Popen's options that start a portable run in a process group of its own, where the
    platform has them."""
    grouping = this_platform().grouping
    if grouping == "windows":
        return {"creationflags": subprocess.CREATE_NEW_PROCESS_GROUP}
    return {"session": {"start_new_session": True}, "group": {"process_group": 0}}.get(
        grouping, {})


def _end_portable(pid: int) -> None:
    """Kill a portable run's process ``pid`` with what the platform has: with its descendants
    (Windows' ``taskkill /T /F``), or with its process group, then the process itself.  The
    caller waits for it (a run's ``Popen``, or a kernel's manager)."""
    platform = this_platform()
    if platform.taskkill:
        try:
            subprocess.run([platform.taskkill, "/T", "/F", "/PID", str(pid)],
                           stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=30, check=False)
        except (OSError, subprocess.SubprocessError):
            pass
    elif platform.grouping in ("session", "group"):
        try:  # (the group outlives its leader: it is the run's, by the pid it started with)
            os.killpg(pid, signal.SIGKILL)
        except OSError:
            pass
    try:  # (on Windows, any signal but Ctrl-C's is TerminateProcess)
        os.kill(pid, getattr(signal, "SIGKILL", signal.SIGTERM))
    except OSError:
        pass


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
    return {"module": str(CONFINE), "hide": secret_paths(),
            "private": [p for p in dict.fromkeys(private) if os.path.isdir(p)]}


def sandbox_config(limits: Limits, seconds: float) -> dict:
    """The settings every sandboxed process applies to itself (see ``child.py``): memory and
    file-size limits, a CPU-time backstop a little past ``seconds``, the import path, the
    codec, the path it is on, and (on the confined path) the confinement."""
    portable = this_platform().portable
    return {
        "memory_bytes": limits.memory_mb * 1024 * 1024,
        "file_bytes": FILE_LIMIT_BYTES,
        "cpu_seconds": int(seconds + KILL_GRACE_S) + 1,
        "path": sandbox_path(),
        "codec": str(CODEC),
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
            done = subprocess.run([sys.executable, "-I", "-S", str(CHILD), "--probe",
                                   json.dumps(config)], cwd=work, env=sandbox_environment(
                                       work, tmp), stdin=subprocess.DEVNULL,
                                  capture_output=True, timeout=30, check=True)
            gaps = json.loads(done.stdout)
            found = tuple(str(gap)[:300] for gap in gaps[:10])
        except (subprocess.SubprocessError, ValueError, TypeError) as exc:
            found = (f"a sandboxed process could not even be confined ({exc})",)
    return found + tuple(_portable_gaps()) if config["portable"] else found
