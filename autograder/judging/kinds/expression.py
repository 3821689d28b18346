"""A single expression (a curvature, a rate); ``kappa = tan(u)/rho`` reads as its right side."""

from __future__ import annotations

from typing import Any

from autograder.judging.kinds.base import Part, Symbolic, as_expression


class Expression(Symbolic):
    name, noun = "expression", "expression"

    def coerce(self, value: Any, part: Part) -> Any:
        return as_expression(value)

    def wanted(self, answer: Any, part: Part) -> str:
        return "a single expression"


KIND = Expression()
