"""Python without the Linux pieces of the sandbox, on Linux: to test the portable path here.

    python without_linux.py [-I] [-S] SCRIPT ARGS...
    python without_linux.py [-I] [-S] -m MODULE ARGS...

runs SCRIPT (or MODULE) as ``__main__`` after :func:`take_away` has taken away from
graspgrade's own code what Windows or macOS lack: the modules ``resource`` and ``fcntl``,
``os.fork``, sessions (``os.setsid``), pidfds, CPU affinity, alarms (``signal.setitimer``,
SIGALRM), UNIX sockets and descriptor passing, libc's ``prctl``, ``unshare`` and ``mount``.
Other code keeps them: the packages it uses have a Windows way of their own (IPython's
shell escapes, asyncio's socket pairs), which Linux's Python does not carry.  With
``$WITHOUT_LINUX_PYTHON`` set (the grader's side) ``sys.executable`` becomes that program, a
shell script that runs this file again, so that the sandbox's own children lack them too.

Importing this module changes nothing (pytest's doctest collection imports it).
"""

import ctypes
import importlib
import importlib.abc
import importlib.util
import os
import runpy
import sys
import types
from pathlib import Path

MODULES = ("resource", "fcntl")
ATTRIBUTES = {"os": {"fork", "forkpty", "setsid", "pidfd_open", "sched_getaffinity",
                     "sched_setaffinity"},
              "signal": {"setitimer", "getitimer", "ITIMER_REAL", "SIGALRM"},
              "socket": {"AF_UNIX", "send_fds", "recv_fds"}}
LIBC = frozenset({"prctl", "unshare", "mount", "umount2", "setns"})
GRADER = [Path(__file__).resolve().parents[1] / "autograder"]
"""Whose code the pieces are taken from; :func:`main` finds the grader it runs (a checkout's,
an installed graspgrade's or a student kit's)."""


def _grader(argv: list[str]) -> Path:
    """The folder of the grader that ``argv`` runs: the one its script is in (a sandbox
    child, ``.../autograder/sandbox/inside/harness.py``), else the one this Python would import."""
    for arg in argv:
        parts = Path(arg).parts
        if arg.endswith(".py") and "autograder" in parts:
            return Path(*parts[:parts.index("autograder") + 1]).resolve()
    spec = importlib.util.find_spec("autograder")
    return Path(spec.origin).resolve().parent if spec and spec.origin else GRADER[0]


IMPORTING = frozenset({"checked_import", "checked_import_module"})
"""The sandbox's check in front of ``import`` (inside/harness.py), which imports for others."""


def _asked_by_grader():
    """Whether the code that asks (for an import, an attribute) is graspgrade's: the caller
    of the caller of this function, past the import system's own frames and the sandbox's
    check of imports."""
    frame = sys._getframe(2)
    while frame.f_code.co_filename.startswith("<frozen") or \
            frame.f_code.co_filename.endswith(os.path.join("importlib", "__init__.py")) or \
            frame.f_code.co_name in IMPORTING:
        frame = frame.f_back
    return Path(frame.f_code.co_filename).resolve().is_relative_to(GRADER[0])


class _Absent(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name in MODULES and _asked_by_grader():
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None


class _Without(types.ModuleType):
    """A module whose ``ATTRIBUTES`` graspgrade's code does not see."""

    def __getattribute__(self, name):
        taken = ATTRIBUTES[types.ModuleType.__getattribute__(self, "__name__")]
        if name in taken and _asked_by_grader():
            raise AttributeError(name)
        return types.ModuleType.__getattribute__(self, name)


class _LibcWithout(ctypes.CDLL):
    """A C library without Linux's own calls, for graspgrade's code (as on macOS)."""

    def __getattr__(self, name):
        if name in LIBC and _asked_by_grader():
            raise AttributeError(name)
        return super().__getattr__(name)


def take_away():
    for name in MODULES:
        sys.modules.pop(name, None)
    sys.meta_path.insert(0, _Absent())
    for name in ATTRIBUTES:
        importlib.import_module(name).__class__ = _Without
    ctypes.CDLL = _LibcWithout


def main():
    argv = sys.argv[1:]
    while argv and argv[0] in ("-I", "-S"):  # the sandbox's flags, already applied
        argv.pop(0)
    GRADER[0] = _grader(argv)
    take_away()
    if os.environ.get("WITHOUT_LINUX_PYTHON"):
        sys.executable = os.environ["WITHOUT_LINUX_PYTHON"]
    if argv[0] == "-m":
        sys.argv = argv[1:]
        runpy.run_module(argv[1], run_name="__main__", alter_sys=True)
    else:
        sys.argv = argv
        runpy.run_path(argv[0], run_name="__main__")


if __name__ == "__main__":
    main()
