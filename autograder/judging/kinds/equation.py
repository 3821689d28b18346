"""An expression for an unknown (the critical radius ``r``), written as it is, as ``r = ...``
or as an equation linear in the unknown, which is solved for it.

Field: ``unknown``, the symbol solved for (required).  The unknown itself is never an answer,
and ``Eq(w, r)`` reads as ``Eq(r, w)`` when ``r`` is the unknown (or one of its aliases) and
``w`` is no name of it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from autograder.judging.kinds.base import KindError, Part, Symbolic, as_expression, single
from autograder.judging.lazy import sympy as sp


class Equation(Symbolic):
    name, noun, fields = "equation", "expression", ("unknown",)

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        unknown = table.get("unknown")
        if not (isinstance(unknown, str) and unknown.isidentifier()):
            raise KindError("an equation needs 'unknown', the symbol it is solved for")
        return {"unknown": unknown}

    def read(self, value: Any, part: Part, aliases: Mapping[str, tuple[str, ...]]) -> Any:
        """``Eq(w, r)`` as ``Eq(r, w)`` when ``r`` is the unknown and ``w`` is no name of it
        (``Eq(R, r)``, with R for the radius as in a paper, stays)."""
        if isinstance(value, str):
            # (not at the top: the codec imports sympy, see kinds.coerce)
            from autograder.sandbox.inside.codec import CodecError, parse_text

            try:
                value = parse_text(value)
            except CodecError:
                return value
        unknown = sp.Symbol(part.options["unknown"])
        names = {unknown.name, *aliases.get(unknown.name, ())}
        if (isinstance(value, sp.Equality) and value.rhs == unknown
                and not (value.lhs.is_Symbol and value.lhs.name in names)):
            return sp.Eq(value.rhs, value.lhs, evaluate=False)
        return value

    def coerce(self, value: Any, part: Part) -> Any:
        value = single(value)
        if not isinstance(value, sp.Equality):
            return as_expression(value)
        unknown = sp.Symbol(part.options["unknown"])
        if isinstance(value.lhs, sp.Symbol):  # what it names (R for the radius, as in a paper)
            return value.rhs if isinstance(value.rhs, sp.Expr) else None
        if isinstance(value.rhs, sp.Symbol) and not value.lhs.has(unknown):
            return value.lhs if isinstance(value.lhs, sp.Expr) else None
        difference = value.lhs - value.rhs
        if not difference.has(unknown):
            return None
        try:
            poly = sp.Poly(difference, unknown)
        except sp.PolynomialError:
            return None
        if poly.degree() != 1:
            return None
        slope, rest = poly.all_coeffs()
        return sp.cancel(-rest / slope)

    def wanted(self, answer: Any, part: Part) -> str:
        unknown = part.options["unknown"]
        return f"an expression for {unknown} (or {unknown} = ...)"

    def trivial(self, got: Any, part: Part) -> str | None:
        unknown = part.options["unknown"]
        return f"is {unknown} itself, the unknown to solve for" if \
            got == sp.Symbol(unknown) else None


KIND = Equation()
