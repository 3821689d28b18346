"""Ending a run, from the grader's side: every process that came of it is found and
killed from here, whatever the run's processes did to themselves (moved to a session of
their own, cleared ``PR_SET_PDEATHSIG``, forked in a loop).  On the portable path, with
what the platform has: ``taskkill /T`` on Windows, the process group elsewhere.
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable
from typing import Any

from autograder.sandbox.platform import this_platform

KILL_GRACE_S = 3.0
UID_BASE = 1 << 30
"""A confined run's own user is UID_BASE + the pid it started as (told to ``confine.py``)."""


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


_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def tree_cpu_s(pid: int) -> float:
    """The CPU time ``pid`` and its descendants have used so far, the children they have
    waited for included (0 where /proc cannot tell).  A process's children are listed per
    thread that started them, so every thread's list is read: a child started from a thread
    that lives on is not the main thread's."""
    total, todo, seen = 0.0, [pid], set()
    while todo:
        process = todo.pop()
        seen.add(process)
        try:
            with open(f"/proc/{process}/stat", "rb") as stat:
                fields = stat.read().rsplit(b")", 1)[1].split()
            total += sum(int(f) for f in fields[11:15]) / _TICKS  # utime stime cutime cstime
            threads = os.listdir(f"/proc/{process}/task")
        except (OSError, ValueError, IndexError):
            continue
        for thread in threads:
            try:
                with open(f"/proc/{process}/task/{thread}/children", "rb") as children:
                    todo += [int(c) for c in children.read().split() if int(c) not in seen]
            except (OSError, ValueError):
                continue
    return total


class ForkedCpu:
    """The CPU time of the runs this process had forked from fork servers.

    Those runs are a server's children, not this process's, so its own process tree
    (:func:`tree_cpu_s`) does not show them: each is sampled from here while it runs, and
    what it used stays counted once it has ended.  ``shared`` (a ``multiprocessing.Value``
    of a double, or None) is where the total is published as it grows: a batch's parent
    adds it to its worker's tree, to hold each submission to its budget of CPU time."""

    INTERVAL_S = 0.25

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._ended = 0.0
        self._live: dict[int, float] = {}
        self.shared: Any = None

    def total(self) -> float:
        with self._lock:
            return self._ended + sum(self._live.values())

    def watch(self, pid: int) -> Callable[..., None]:
        """Sample the run ``pid`` until the function returned is called, before the run's
        processes are ended: its last sample is taken then, and it may be given what the
        run is known to have used in all (a run that ended by itself, as its server saw
        it: a run shorter than a sample's interval is counted too)."""
        stopped = threading.Event()

        def sample() -> None:
            while not stopped.wait(self.INTERVAL_S):
                self._note(pid)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()

        def stop(known: float = 0.0) -> None:
            stopped.set()
            sampler.join()
            self._note(pid)
            with self._lock:
                self._ended += max(self._live.pop(pid, 0.0), known)
            self._publish()

        return stop

    def _note(self, pid: int) -> None:
        used = tree_cpu_s(pid)
        with self._lock:
            self._live[pid] = max(used, self._live.get(pid, 0.0))  # (0 once it is gone)
        self._publish()

    def _publish(self) -> None:
        if self.shared is not None:
            self.shared.value = self.total()


FORKED_CPU = ForkedCpu()
"""This process's forked runs (a batch's worker publishes it: ``FORKED_CPU.shared``)."""


def _of_run(pid: int, processes: dict[int, tuple[int, int, int, str]]) -> set[int]:
    """``pid``, the processes descended from it, those of its process group, and every
    process of the run's own user (``inside/confine.py`` gives a run the uid UID_BASE + the pid it
    started as)."""
    children: dict[int, list[int]] = {}
    for child, (parent, _, _, _) in processes.items():
        children.setdefault(parent, []).append(child)
    found, todo = set(), [pid] if pid in processes else []
    while todo:
        found.add(todo[-1])
        todo += [c for c in children.get(todo.pop(), ()) if c not in found]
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
