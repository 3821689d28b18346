"""A table of integers (Kim's finger counts), as a matrix or a nested list; compared cell by
cell.  A table of booleans is read as feasibility: True where the answer's cell is >= 0.
The key holds each cell's hash, read both ways."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from autograder.judging.kinds.base import (
    EntryDiff,
    Context,
    Kind,
    Outcome,
    Part,
    as_integer,
    cell,
    rows,
)
from autograder.judging.lazy import sympy as sp

FEASIBILITY = "read as a table of feasible (True) / infeasible (False)"


def _booleans(got: Any) -> bool:
    return all(isinstance(e, sp.logic.boolalg.BooleanAtom) for row in got for e in row)


def _cells(value: Any) -> list[list[Any]]:
    return value.tolist() if isinstance(value, sp.MatrixBase) else [list(r) for r in value]


def _feasible(table: list[list[Any]]) -> list[list[Any]]:
    return [[sp.true if c >= 0 else sp.false for c in row] for row in table]


def _compared(got: Any, size: tuple[int, int], equal: Callable[[int, int], bool],
              expected: Callable[[int, int], Any], booleans: bool) -> Outcome:
    """The outcome of a cell-by-cell comparison of ``got`` with a table of ``size``."""
    diff = tuple(EntryDiff(i, j, got[i][j], expected(i, j), cell(i, j))
                 for i in range(size[0]) for j in range(size[1]) if not equal(i, j))
    return Outcome(not diff, diff, (FEASIBILITY,) if booleans else ())


class Table(Kind):
    name, noun, tabular = "table", "table", True

    def coerce(self, value: Any, part: Part) -> Any:
        found = rows(value)
        if found is None or not found[0]:
            return None
        cells = [as_integer(e) if not isinstance(e, sp.logic.boolalg.BooleanAtom) else e
                 for r in found for e in r]
        if any(c is None for c in cells):
            return None
        width = len(found[0])
        return tuple(tuple(cells[i:i + width]) for i in range(0, len(cells), width))

    def wanted(self, answer: Any, part: Part) -> str:
        table = _cells(answer)
        return f"a {len(table)}x{len(table[0])} table of integers (a matrix or a nested list)"

    def shape(self, got: Any, answer: Any) -> str | None:
        table = _cells(answer)
        if (len(got), len(got[0])) != (len(table), len(table[0])):
            return f"{len(got)}x{len(got[0])}"
        return None

    place = staticmethod(cell)

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        booleans = _booleans(got)
        table = _feasible(_cells(want)) if booleans else _cells(want)
        return _compared(got, (len(table), len(table[0])),
                         lambda i, j: got[i][j] == table[i][j], lambda i, j: table[i][j],
                         booleans)

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> dict:
        table = _cells(value)
        return {form: [[seal.digest(form, context, i, j, sp.sympify(c))
                        for j, c in enumerate(row)] for i, row in enumerate(cells)]
                for form, cells in (("cell", table), ("feasible", _feasible(table)))}

    def same_sealed(self, got: Any, sealed: dict, seal: Any, context: str,
                    part: Part) -> Outcome:
        booleans = _booleans(got)
        form = "feasible" if booleans else "cell"
        cells = sealed[form]
        if (len(got), len(got[0])) != (len(cells), len(cells[0])):
            return Outcome(False)
        return _compared(got, (len(cells), len(cells[0])),
                         lambda i, j: seal.digest(form, context, i, j, got[i][j]) == cells[i][j],
                         lambda i, j: None, booleans)


KIND = Table()
