"""A matrix of any shape (a stiffness matrix, a metric); a flat list reads as one row."""

from __future__ import annotations

from typing import Any

from autograder.judging.kinds.base import Part, Symbolic, as_matrix, cell, flat, same_shape
from autograder.judging.lazy import sympy as sp


class Matrix(Symbolic):
    name, noun, structured = "matrix", "matrix", True

    def coerce(self, value: Any, part: Part) -> Any:
        if flat(value):
            return sp.ImmutableMatrix([value])
        return as_matrix(value)

    def wanted(self, answer: Any, part: Part) -> str:
        return f"a {answer.rows}x{answer.cols} matrix"

    shape = staticmethod(same_shape)
    place = staticmethod(cell)


KIND = Matrix()
