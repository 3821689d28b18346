"""A number within a relative tolerance of the answer (absolute when the answer is 0).

Field: ``tolerance``, a relative tolerance in [0, 1) (default 1e-9).  The key holds the
answer's exact hash and, for a tolerance, the grid cells (in log scale) that lie within it:
whole coarse cells, and at the two edges fine ones, so that the kit's band matches the full
grader's to within 1/8192 of the tolerance.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from autograder.judging.kinds.base import (
    EntryDiff,
    Context,
    Kind,
    KindError,
    Outcome,
    Part,
    as_number,
)
from autograder.judging.lazy import sympy as sp

DEFAULT_TOLERANCE = 1e-9


def tolerance(part: Part) -> float:
    return part.options.get("tolerance", DEFAULT_TOLERANCE)


class Number(Kind):
    name, noun, signed, fields = "number", "number", True, ("tolerance",)

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        value = table.get("tolerance", DEFAULT_TOLERANCE)
        if not isinstance(value, (int, float)) or isinstance(value, bool) \
                or not 0 <= value < 1:
            raise KindError("'tolerance' must be a relative tolerance in [0, 1)")
        return {"tolerance": float(value)}

    def coerce(self, value: Any, part: Part) -> Any:
        return as_number(value)

    def wanted(self, answer: Any, part: Part) -> str:
        return "a number"

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        g, w = sp.N(got, 30), sp.N(want, 30)
        if not g.is_real:  # a complex number is no value of a real quantity, however near
            return Outcome(False, (EntryDiff(0, 0, got, want),))
        size = abs(w) if w != 0 else 1
        if abs(g - w) <= tolerance(part) * size:
            note = f"within the tolerance of {tolerance(part):g}" if g != w else None
            return Outcome(True, notes=(note,) if note else ())
        return Outcome(False, (EntryDiff(0, 0, got, want),))

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> dict:
        want, band = sp.N(value, seal.WORKING), tolerance(part)
        sealed: dict[str, Any] = {"exact": seal.digest("number", context, seal.canonical(want)),
                                  "zero": None, "coarse": [], "fine": []}
        if want == 0:
            sealed["zero"] = seal.digest("zero", context)
            return sealed
        if not band:
            return sealed
        sign, size, exact = "+" if want > 0 else "-", abs(want), sp.Rational(str(band))
        low = seal.grid_position(size * (1 - exact), band)
        high = seal.grid_position(size * (1 + exact), band)
        first, last = int(sp.floor(low)), int(sp.floor(high))
        sealed["coarse"] = [seal.digest("coarse", context, sign, k)
                            for k in range(first + 1, last)]
        sealed["fine"] = [seal.digest("fine", context, sign, m)
                          for k in {first, last} for m in range(k * seal.FINE, (k + 1) * seal.FINE)
                          if low <= sp.Rational(2 * m + 1, 2 * seal.FINE) <= high]
        return sealed

    def same_sealed(self, got: Any, sealed: dict, seal: Any, context: str,
                    part: Part) -> Outcome:
        wrong = Outcome(False, (EntryDiff(0, 0, got, None),))
        number = sp.N(got, seal.DIGITS)
        if not number.is_real:
            return wrong
        if seal.digest("number", context, seal.canonical(sp.N(got, seal.WORKING))) == \
                sealed["exact"]:
            return Outcome(True)
        band = tolerance(part)
        inside = abs(number) <= band and seal.digest("zero", context) == sealed.get("zero")
        if not inside and number != 0 and band:
            coarse, fine = seal.cells(context, number, band)
            inside = coarse in sealed["coarse"] or fine in sealed["fine"]
        if inside:
            return Outcome(True, notes=(f"within the tolerance of {band:g}",))
        return wrong


KIND = Number()
