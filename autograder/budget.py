"""Time and size budgets for work on a student's expressions in the grader's own process.

A submission's values are data, but sympy work on them is not bounded by their size alone: an
entry ``x**(10**1999)`` makes evaluation at a point compute an integer of astronomic size, an
identically zero polynomial makes ``cancel`` expand it, a 200,000-node answer makes diagnosis
take minutes.  Two defences, both on the grader's side:

- :func:`oversized` refuses, before any work, a value with too many nodes, an integer with too
  many digits, or too large an exponent (work that no alarm could interrupt, since Python's
  big-integer arithmetic does not return to the interpreter until it is done);
- :class:`Deadline` bounds the CPU time of everything else with ``SIGPROF``, and its wall-clock
  time, as a generous backstop, with ``SIGALRM``.  Deadlines nest: an inner one (a proof's own
  few seconds) never outlives the outer (the question's).

Alarms exist only in the main thread, and only where the platform has ``signal.setitimer``
(Windows has not); elsewhere a deadline does not interrupt, and only the size limits hold.
"""

from __future__ import annotations

import signal
import threading
import time
from typing import Any

from autograder.judging.lazy import sympy as sp

MAX_NODES = 20_000  # per value
MAX_DIGITS = 400  # per integer, numerator or denominator
_MAX_BITS = int(MAX_DIGITS * 3.33)
MAX_EXPONENT = 1_000  # |integer exponent|


class OverBudget(Exception):
    """A deadline ran out; ``deadline`` says which one."""

    def __init__(self, deadline: "Deadline") -> None:
        super().__init__(f"over the budget of {deadline.seconds:g} s")
        self.deadline = deadline


def oversized(value: Any) -> str | None:
    """Why ``value`` is too large to work on safely, or None."""
    items = value if isinstance(value, (list, tuple, sp.MatrixBase)) else [value]
    nodes = 0
    stack = [e for e in items]
    while stack:
        node = stack.pop()
        if isinstance(node, (list, tuple)):
            stack.extend(node)
            continue
        if not isinstance(node, sp.Basic):
            continue
        nodes += 1
        if nodes > MAX_NODES:
            return f"it has more than {MAX_NODES:,} terms and factors"
        if isinstance(node, sp.Rational) and max(abs(node.p), node.q).bit_length() > _MAX_BITS:
            return f"it holds a number of more than {MAX_DIGITS} digits"
        if (isinstance(node, sp.Pow) and node.exp.is_Integer
                and abs(node.exp) > MAX_EXPONENT):
            return f"it raises to a power larger than {MAX_EXPONENT}"
        stack.extend(node.args)
    return None


WALL_FACTOR, WALL_EXTRA_S = 5, 10.0
"""A budget of CPU seconds is also bounded in wall-clock time, as a backstop for work that
waits rather than computes: ``WALL_FACTOR`` times it plus ``WALL_EXTRA_S`` (room for a machine
busy with other work, on which the same CPU time takes longer)."""


def wall_backstop(cpu_s: float) -> float:
    """The wall-clock time a budget of ``cpu_s`` CPU seconds may take in all."""
    return WALL_FACTOR * cpu_s + WALL_EXTRA_S


class _Timer:
    """One interval timer (``ITIMER_PROF``: this process's CPU time; ``ITIMER_REAL``: wall
    time) armed for a deadline, nested inside whatever deadline armed it before."""

    def __init__(self, which: int, signum: int, clock: Any) -> None:
        self.which, self.signum, self.clock = which, signum, clock

    def arm(self, seconds: float, expire: Any) -> None:
        now = self.clock()
        outer_left = signal.getitimer(self.which)[0]
        self.outer_end = now + outer_left if outer_left > 0 else None
        end = now + seconds
        self.cut = self.outer_end is not None and self.outer_end < end
        self.previous = signal.signal(self.signum, lambda *args: expire(self, args))
        signal.setitimer(self.which, max(min(end, self.outer_end or end) - now, 1e-3))

    def disarm(self) -> None:
        signal.setitimer(self.which, 0)
        signal.signal(self.signum, self.previous)
        if self.outer_end is not None:  # hand the rest of its time back to the outer one
            signal.setitimer(self.which, max(self.outer_end - self.clock(), 1e-3))


class Deadline:
    """``with Deadline(s):`` raises :class:`OverBudget` once the block has used ``s`` seconds
    of this process's CPU time, or :func:`wall_backstop` of it in wall-clock time, whichever
    comes first (main thread, where the platform has interval timers).  Counting CPU time
    makes a verdict the same on a busy machine as on a quiet one."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds
        self._active = (threading.current_thread() is threading.main_thread()
                        and hasattr(signal, "setitimer"))

    def __enter__(self) -> "Deadline":
        if not self._active:
            return self
        self._timers = (_Timer(signal.ITIMER_PROF, signal.SIGPROF, time.process_time),
                        _Timer(signal.ITIMER_REAL, signal.SIGALRM, time.monotonic))
        for timer, seconds in zip(self._timers, (self.seconds, wall_backstop(self.seconds))):
            timer.arm(seconds, self._expire)
        return self

    def _expire(self, timer: _Timer, args: tuple) -> None:
        if timer.cut and callable(timer.previous):
            timer.previous(*args)  # the time that ran out was the outer deadline's
        raise OverBudget(self)

    def __exit__(self, *exc: object) -> None:
        if not self._active:
            return
        for timer in reversed(self._timers):
            timer.disarm()

    def expired(self, error: OverBudget) -> bool:
        """Whether ``error`` is this deadline's own (not an outer one's) to handle."""
        return error.deadline is self


PRINT_BUDGET_S = 2.0
"""How long printing one value may take (sympy's printers evaluate numbers to order the terms
of a sum, which a student's value can make endless)."""

_UNPRINTABLE: set[str] = set()  # the type and hash of each value that ran out of time


def printed(show: Any, value: Any, seconds: float = PRINT_BUDGET_S) -> Any:
    """``show(value)``, or a placeholder text if it takes longer than ``seconds``; a value
    that ran out once is not tried again."""
    try:
        key = f"{type(value).__name__}:{hash(value)}"
    except TypeError:  # a list, a mutable matrix: tried each time
        key = None
    if key in _UNPRINTABLE:
        return f"(not shown: printing it took more than {seconds:g} s of computing)"
    deadline = Deadline(seconds)
    try:
        with deadline:
            return show(value)
    except OverBudget as error:
        if not deadline.expired(error):
            raise
        if key is not None:
            _UNPRINTABLE.add(key)
        return f"(not shown: printing it took more than {seconds:g} s of computing)"
