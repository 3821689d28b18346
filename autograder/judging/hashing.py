"""Hashing values for the student kit's sealed key: the salt, the points, and how a value
is evaluated there and hashed, entry by entry.

Both sides hash through :class:`Seal`: ``graspgrade kit`` the reference's values
(:mod:`autograder.authoring.keybuilder`), the kit a student's (:mod:`autograder.judging.
sealed_truth`).  Equal hashes are equal values at the points.  The points follow from the
salt, which the key holds: they are no secret.
"""

from __future__ import annotations

import functools
import hashlib
from decimal import ROUND_HALF_EVEN, Decimal, localcontext
from typing import Any

import mpmath
import sympy as sp

from autograder.judging.compare import POINTS, Domains

DIGITS = 30  # significant digits a value is hashed at
WORKING = 50  # digits a value that is not rational is evaluated to
ZERO = Decimal("1e-40")  # smaller than this counts as 0 (a numeric evaluation of 0)
COARSE = 16  # tolerance / cell ratio of a number's coarse grid
FINE = 256  # fine cells per coarse cell at the edges of the tolerance
FLOAT_CELL = 1e-12  # the relative width of a float cell


# --------------------------------------------------------------------------- values and hashes

def _decimal(value: Any) -> Decimal:
    if isinstance(value, sp.Rational):
        with localcontext() as ctx:
            ctx.prec = 2 * DIGITS
            return Decimal(value.p) / Decimal(value.q)
    return Decimal(str(sp.Float(value, WORKING)))


def _digits(value: Decimal, exact: bool = False) -> str:
    """``value`` to 30 significant digits; a value evaluated numerically (not ``exact``)
    below 1e-40 is 0 (the noise of an evaluated 0)."""
    if value == 0 or not exact and abs(value) < ZERO:
        return "0"
    with localcontext() as ctx:
        ctx.prec, ctx.rounding = DIGITS, ROUND_HALF_EVEN
        return format((+value).normalize(), "e")


def canonical(value: Any) -> str:
    """An evaluated entry as the key hashes it: 30 significant digits (real, then imaginary
    part), ``0``, or ``undefined`` at a pole."""
    if not isinstance(value, sp.Basic) or value.has(sp.nan, sp.zoo, sp.oo, -sp.oo) \
            or not value.is_number:
        return "undefined"
    if value.is_Rational:
        return _digits(_decimal(value), exact=True)
    real, imaginary = (_digits(_decimal(p)) for p in value.as_real_imag())
    return real if imaginary == "0" else f"{real}{imaginary}i"


def near_rounding_edge(value: Any) -> bool:
    """Whether an evaluated reference value lies so near the edge between two roundings, or
    so near 0, that an equal value evaluated another way might hash differently."""
    if not isinstance(value, sp.Basic) or not value.is_number:
        return False  # undefined at every salt alike (a mistake's 1/0): hashed as such
    parts = [value] if value.is_Rational else list(value.as_real_imag())
    for part in parts:
        number = _decimal(part)
        if number == 0:
            continue
        if abs(number) < Decimal("1e-30"):
            return True
        exponent = number.adjusted() - DIGITS + 1
        with localcontext() as ctx:
            ctx.prec = 2 * DIGITS
            scaled = abs(number).scaleb(-exponent)
            fraction = scaled - scaled.to_integral_value(rounding="ROUND_FLOOR")
            if abs(fraction - Decimal("0.5")) < Decimal("1e-9"):
                return True
    return False


def grid_position(size: Any, tolerance: float) -> Any:
    """Where a positive number is on a tolerance's grid, in coarse cells: cell k holds the
    numbers from (1 + tolerance/16)**k to (1 + tolerance/16)**(k + 1)."""
    return sp.N(sp.log(size) / sp.log(1 + sp.Rational(str(tolerance)) / COARSE), WORKING)


def grid_cells(value: Any, tolerance: float) -> tuple[int, int]:
    """The coarse and the fine grid cell a nonzero number's size is in."""
    position = grid_position(abs(value), tolerance)
    return int(sp.floor(position)), int(sp.floor(position * FINE))


@functools.lru_cache(maxsize=1024)
def band(want: Any, tolerance: float) -> tuple[range, tuple[int, ...]]:
    """The grid cells that make up the band of a relative ``tolerance`` around a nonzero
    number: whole coarse cells inside it, and at its two edges the fine cells whose centres
    lie within it (so the band is the exact one to within 1/8192 of the tolerance).  Kept per
    answer: the full grader asks it of every candidate number."""
    size, exact = abs(want), sp.Rational(str(tolerance))
    low = grid_position(size * (1 - exact), tolerance)
    high = grid_position(size * (1 + exact), tolerance)
    first, last = int(sp.floor(low)), int(sp.floor(high))
    fine = tuple(m for k in sorted({first, last}) for m in range(k * FINE, (k + 1) * FINE)
                 if low <= sp.Rational(2 * m + 1, 2 * FINE) <= high)
    return range(first + 1, last), fine


def in_band(got: Any, want: Any, tolerance: float) -> bool:
    """Whether a nonzero real number of ``want``'s sign is in its tolerance's :func:`band`:
    the full grader's test, cell for cell the one the kit makes on hashes, so the two agree
    on values at the very edge of a tolerance (a swept 1.0100000000000002 for 1 within 1%)."""
    if (got > 0) != (want > 0) or got == 0:
        return False
    coarse, fine = band(want, tolerance)
    cell, fine_cell = grid_cells(got, tolerance)
    return cell in coarse or fine_cell in fine


class Seal:
    """The key's salt, its points, and how a value is evaluated and hashed there.  Both the
    kit (on students' values) and ``graspgrade kit`` (on the reference's) hash through it;
    a kind's own sealing (:meth:`autograder.judging.kinds.base.Kind.seal`) is given one."""

    WORKING, DIGITS = WORKING, DIGITS
    canonical, band = staticmethod(canonical), staticmethod(band)

    def __init__(self, salt: str, domains: Domains | None = None) -> None:
        self.salt, self.domains = salt, domains or {}
        self._values: dict[tuple[sp.Basic, int], Any] = {}

    def digest(self, *parts: object, size: int = 24) -> str:
        text = "\x1f".join(str(p) for p in (self.salt, *parts))
        return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:size]

    def value_of(self, name: str, k: int) -> sp.Rational:
        """Symbol ``name``'s value at point ``k``: a rational between 0.5 and 10 (as the
        full grader's points), moved into the symbol's domain if it has one, the same for
        every symbol of that name."""
        h = hashlib.sha256(f"{self.salt}\x1fpoint\x1f{name}\x1f{k}".encode(
            "utf-8", "surrogatepass")).digest()
        top = 10**6 + int.from_bytes(h[:8], "big") % (9 * 10**6 + 1)
        bottom = 10**6 + int.from_bytes(h[8:16], "big") % (10**6 + 1)
        value = sp.Rational(top, bottom)
        return self.domains[name].place(value) if name in self.domains else value

    def at(self, entry: sp.Basic, k: int) -> Any:
        """``entry`` evaluated at point ``k``: exact when rational, else to 50 digits."""
        slot = (entry, k)
        if slot not in self._values:
            point = {s: self.value_of(s.name, k) for s in entry.free_symbols}
            value = entry.xreplace(point) if point else entry
            if not value.is_Rational and value.is_number and \
                    not value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
                value = sp.N(value, WORKING)
            self._values[slot] = value
        return self._values[slot]

    def values(self, entry: sp.Basic) -> list[Any]:
        return [self.at(entry, k) for k in range(POINTS)]

    def zero(self, context: str, index: int) -> str:
        return self.digest("entry", context, index, "|".join(["0"] * POINTS))

    def whole(self, context: str, value: sp.MatrixBase) -> str:
        rows = ["|".join(canonical(v) for v in self.values(e)) for e in value]
        return self.digest("whole", context, f"{value.rows}x{value.cols}", *rows)

    def ratios(self, value: sp.MatrixBase, by: int) -> list[list[Any]] | None:
        """Each entry's values divided by entry ``by``'s at the first point (None when that
        is 0 or undefined): what a value and any constant times it share."""
        unit = self.at(value[by], 0)
        if unit == 0 or canonical(unit) == "undefined":
            return None

        def ratio(entry: sp.Basic, k: int) -> Any:
            quotient = self.at(entry, k) / unit
            return quotient if quotient.is_Rational else sp.N(quotient, WORKING)

        return [[ratio(e, k) for k in range(POINTS)] for e in value]

    def hashed(self, context: str, index: int, values: list[Any]) -> str:
        """The hash of one entry's values at the points."""
        return self.digest("entry", context, index, "|".join(canonical(v) for v in values))

    def near(self, context: str, index: int, k: int, value: Any, offset: int = 0) -> str | None:
        """The hash of the float cell (a relative 1e-12 wide) a nonzero value at point ``k``
        is in, ``offset`` cells on; None for 0 or a value that is not a real number."""
        number = sp.N(value, DIGITS)
        if not number.is_number or not number.is_real or number == 0:
            return None
        with mpmath.workdps(DIGITS):
            cell = int(mpmath.floor(mpmath.log(abs(mpmath.mpf(number))) /
                                    mpmath.log1p(FLOAT_CELL))) + offset
        return self.digest("near", context, index, k, "+" if number > 0 else "-", cell,
                           size=12)

    def evaluated(self) -> list[Any]:
        """Every value evaluated so far (the builder checks none is near a rounding edge)."""
        return list(self._values.values())

    def cells(self, context: str, value: Any, tolerance: float) -> tuple[str, str]:
        """The hashes of the coarse and the fine grid cell a nonzero real number is in."""
        sign = "+" if value > 0 else "-"
        coarse, fine = grid_cells(value, tolerance)
        return (self.digest("coarse", context, sign, coarse),
                self.digest("fine", context, sign, fine))
