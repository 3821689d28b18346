"""A number within a relative tolerance of the answer (absolute when the answer is 0).

Field: ``tolerance``, a relative tolerance in [0, 1) (default 1e-9).  The key holds the
answer's exact hash and, for a tolerance, the grid cells (in log scale) that lie within it:
whole coarse cells, and at the two edges fine ones.  The full grader decides by the same
cells (:func:`autograder.judging.hashing.in_band`), so the two agree to the last value; the
band is the exact one to within 1/8192 of the tolerance.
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

    def kit_default(self, options: Mapping[str, Any]) -> str:
        """Hidden within a tolerance: the band's cells, hashed with the key's public salt, can
        be searched for, which gives the answer to within the tolerance."""
        return "hidden" if options["tolerance"] else "check"

    def coerce(self, value: Any, part: Part) -> Any:
        return as_number(value)

    def wanted(self, answer: Any, part: Part) -> str:
        return "a number"

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        from autograder.judging.hashing import DIGITS, WORKING, canonical, in_band  # sympy

        g, w = sp.N(got, DIGITS), sp.N(want, WORKING)
        if not g.is_real:  # a complex number is no value of a real quantity, however near
            return Outcome(False, (EntryDiff(0, 0, got, want),))
        band = tolerance(part)
        if canonical(sp.N(got, WORKING)) == canonical(w):  # equal to 30 digits, as the kit's
            return Outcome(True)
        inside = abs(g) <= band if w == 0 else bool(band) and in_band(g, w, band)
        if inside:
            return Outcome(True, notes=(f"within the tolerance of {band:g}",))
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
        sign = "+" if want > 0 else "-"
        coarse, fine = seal.band(want, band)
        sealed["coarse"] = [seal.digest("coarse", context, sign, k) for k in coarse]
        sealed["fine"] = [seal.digest("fine", context, sign, m) for m in fine]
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
