"""Time and size budgets for work on a student's expressions in the grader's own process.

A submission's values are data, but sympy work on them is not bounded by their size alone: an
entry ``x**(10**1999)`` makes evaluation at a point compute an integer of astronomic size, an
identically zero polynomial makes ``cancel`` expand it, a 200,000-node answer makes diagnosis
take minutes.  Two defences, both on the grader's side:

- :func:`oversized` refuses, before any work, a value with too many nodes, an integer with too
  many digits, or too large an exponent (work that no alarm could interrupt, since Python's
  big-integer arithmetic does not return to the interpreter until it is done);
- :class:`Deadline` bounds the wall-clock time of everything else with ``SIGALRM``.  Deadlines
  nest: an inner one (a proof's own few seconds) never outlives the outer (the question's).

Alarms exist only in the main thread, and only where the platform has ``signal.setitimer``
(Windows has not); elsewhere a deadline does not interrupt, and only the size limits hold.
"""

from __future__ import annotations

import signal
import threading
import time
from typing import Any

import sympy as sp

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


class Deadline:
    """``with Deadline(s):`` raises :class:`OverBudget` after ``s`` seconds (main thread,
    where the platform has alarms)."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds
        self._active = (threading.current_thread() is threading.main_thread()
                        and hasattr(signal, "setitimer"))

    def __enter__(self) -> "Deadline":
        if not self._active:
            return self
        now = time.monotonic()
        outer_left = signal.getitimer(signal.ITIMER_REAL)[0]
        self._outer_end = now + outer_left if outer_left > 0 else None
        end = now + self.seconds
        self._cut = self._outer_end is not None and self._outer_end < end
        self._previous = signal.signal(signal.SIGALRM, self._expire)
        signal.setitimer(signal.ITIMER_REAL, max(min(end, self._outer_end or end) - now, 1e-3))
        return self

    def _expire(self, *args: Any) -> None:
        if self._cut and callable(self._previous):
            self._previous(*args)  # the time that ran out was the outer deadline's
        raise OverBudget(self)

    def __exit__(self, *exc: object) -> None:
        if not self._active:
            return
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, self._previous)
        if self._outer_end is not None:  # hand the rest of its time back to the outer one
            signal.setitimer(signal.ITIMER_REAL, max(self._outer_end - time.monotonic(), 1e-3))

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
        return f"(not shown: printing it took longer than {seconds:g} s)"
    deadline = Deadline(seconds)
    try:
        with deadline:
            return show(value)
    except OverBudget as error:
        if not deadline.expired(error):
            raise
        if key is not None:
            _UNPRINTABLE.add(key)
        return f"(not shown: printing it took longer than {seconds:g} s)"
