"""What this machine offers the sandbox, probed piece by piece (never guessed from the name of
the system), and so which of the sandbox's two paths runs student code.

The **confined** path is the Linux one, and needs every piece :func:`_confined_path_lacks`
looks for: resource limits, ``fcntl``, ``os.fork``, sessions, alarms, UNIX sockets that pass
descriptors (the fork server), pidfds, pipes that ``select`` can poll, ``/proc``, and libc's
``prctl``, ``unshare`` and ``mount`` (the namespaces).  Where one is missing (macOS, Windows),
or where ``GRASPGRADE_PORTABLE=1``, the **portable** path runs each file in a plain
subprocess instead: limited, grouped and killed with what the platform has, its values
coming back through a file (``process.confinement_gaps`` names what it then lacks).

Standard library only, like the rest of the run stage before sympy is imported.
"""

from __future__ import annotations

import ctypes
import importlib
import os
import select
import shutil
import signal
import socket
import subprocess
from dataclasses import dataclass
from functools import lru_cache

FORCE_VARIABLE = "GRASPGRADE_PORTABLE"


@dataclass(frozen=True)
class Platform:
    """The probe's findings."""

    lacks: tuple[str, ...]  # the pieces of the confined path this machine does not have
    forced: bool  # GRASPGRADE_PORTABLE=1
    grouping: str  # how a portable run's processes are grouped: session|group|windows|none
    taskkill: str | None  # Windows' taskkill, which ends a process and its descendants
    pollable_pipes: bool  # select() works on pipes (not on Windows)

    @property
    def portable(self) -> bool:
        return self.forced or bool(self.lacks)


def _importable(name: str) -> bool:
    try:
        importlib.import_module(name)
    except ImportError:
        return False
    return True


def _libc_has(*names: str) -> bool:
    try:
        libc = ctypes.CDLL(None)
    except (OSError, TypeError, ValueError):  # Windows loads no library by None
        return False
    return all(hasattr(libc, name) for name in names)


def _pipes_pollable() -> bool:
    read, write = os.pipe()
    try:
        select.select([read], [], [], 0)
    except (OSError, ValueError):
        return False
    finally:
        os.close(read)
        os.close(write)
    return True


def _confined_path_lacks(pollable_pipes: bool) -> tuple[str, ...]:
    needs = {
        "resource limits": _importable("resource"),
        "fcntl": _importable("fcntl"),
        "os.fork": hasattr(os, "fork"),
        "sessions": hasattr(os, "setsid") and hasattr(os, "killpg"),
        "alarms": hasattr(signal, "setitimer") and hasattr(signal, "SIGALRM"),
        "UNIX sockets passing descriptors": (hasattr(socket, "AF_UNIX")
                                             and hasattr(socket, "send_fds")),
        "pidfds": hasattr(os, "pidfd_open") and hasattr(select, "poll"),
        "pollable pipes": pollable_pipes,
        "/proc": os.path.isfile("/proc/self/status"),
        "prctl, unshare and mount": _libc_has("prctl", "unshare", "mount"),
    }
    return tuple(name for name, present in needs.items() if not present)


def _grouping() -> str:
    if hasattr(subprocess, "CREATE_NEW_PROCESS_GROUP"):
        return "windows"
    if hasattr(os, "killpg"):
        if hasattr(os, "setsid"):
            return "session"
        if hasattr(os, "setpgid"):
            return "group"
    return "none"


@lru_cache(maxsize=1)
def this_platform() -> Platform:
    """What this machine offers (probed once per process)."""
    pollable = _pipes_pollable()
    grouping = _grouping()
    return Platform(lacks=_confined_path_lacks(pollable),
                    forced=os.environ.get(FORCE_VARIABLE) == "1", grouping=grouping,
                    taskkill=shutil.which("taskkill") if grouping == "windows" else None,
                    pollable_pipes=pollable)
