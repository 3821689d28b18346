"""A vector: a flat list, a one-row or a one-column matrix, read as a column."""

from __future__ import annotations

from typing import Any

from autograder.judging.kinds.base import Part, Symbolic, as_matrix, entries, flat, item
from autograder.judging.lazy import sympy as sp


class Vector(Symbolic):
    name, noun, structured = "vector", "vector", True

    def coerce(self, value: Any, part: Part) -> Any:
        if flat(value):
            return sp.ImmutableMatrix(value)
        matrix = as_matrix(value)
        if matrix is None or 1 not in matrix.shape:
            return None
        return matrix if matrix.cols == 1 else matrix.T

    def wanted(self, answer: Any, part: Part) -> str:
        return f"a vector of {entries(len(answer))} (a list, a row or a column)"

    def shape(self, got: Any, answer: Any) -> str | None:
        return None if got.shape == answer.shape else f"a vector of {entries(len(got))}"

    place = staticmethod(item)


KIND = Vector()
