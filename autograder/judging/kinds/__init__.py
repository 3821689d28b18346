"""The kinds of answer an assignment can ask for, each defined in one place.

A kind says how a student's value is read (*coercion*: a flat list read as a vector, ``r = w``
read as ``w``), what a right answer looks like in words, how two values are compared, and
where in a value a difference is.  Every question part names its kind in assignment.toml;
the judge asks the kind and knows no kind by name.

Symbolic kinds (matrix, vector, expression, equation) are compared entry by entry, as
matrices, by :mod:`autograder.judging.judge`: under the assignment's symbol readings and
specialisations, proved equal or not, and diagnosed against the mistake catalog and
structural relations.  The other kinds compare here, by :attr:`Kind.same`: integers and
tables exactly, numbers within the part's relative tolerance, and a *checked* answer by the
reference's own checker function.

Adding a kind is one :class:`Kind` entry in :data:`KINDS`.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol


def _sympy_when_used() -> Any:
    """sympy, loaded on first use: reading an assignment.toml needs only the kinds' names,
    and the time sympy takes to import is better spent while the sandbox starts."""
    if "sympy" in sys.modules:
        return sys.modules["sympy"]
    spec = importlib.util.find_spec("sympy")
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules["sympy"] = module
    spec.loader.exec_module(module)
    return module


sp = _sympy_when_used()


class Part(Protocol):
    """What a kind reads of a question part (:class:`autograder.authoring.assignment.Part`)."""

    kind: str
    unknown: str | None  # the symbol an equation is solved for
    tolerance: float  # a number's relative tolerance


@dataclass(frozen=True)
class EntryDiff:
    """One place where a value differs from the answer, with both sides there."""

    row: int
    col: int
    got: Any
    expected: Any
    place: str = ""  # how the report names it: "(2,3)", "entry 2", or "" for a single value


@dataclass(frozen=True)
class Outcome:
    """What a non-symbolic kind's comparison found."""

    correct: bool
    diff: tuple[EntryDiff, ...] = ()
    notes: tuple[str, ...] = ()  # how it was read: "a table of feasible (True) / ..."
    details: tuple[str, ...] = ()  # the checker's sentence


# --------------------------------------------------------------------------- reading values

def _rows(value: Any) -> list[list[Any]] | None:
    """A matrix or a rectangular nested list as a list of rows."""
    if isinstance(value, sp.MatrixBase):
        return value.tolist()
    if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
        if len({len(r) for r in value}) == 1:
            return value
    return None


def as_matrix(value: Any) -> sp.ImmutableMatrix | None:
    """A matrix, or a rectangular nested list of expressions, as a matrix; else None."""
    rows = _rows(value)
    if rows is None or not rows[0] or not all(isinstance(e, sp.Expr) for r in rows for e in r):
        return None
    return sp.ImmutableMatrix(rows)


def _as_matrix(value: Any, part: Part | None = None) -> sp.ImmutableMatrix | None:
    """A matrix kind's value: a matrix, a nested list, or a flat list read as one row."""
    if isinstance(value, list) and value and all(isinstance(e, sp.Expr) for e in value):
        return sp.ImmutableMatrix([value])
    return as_matrix(value)


def _as_vector(value: Any, part: Part | None = None) -> sp.ImmutableMatrix | None:
    """A flat list, a one-row or a one-column matrix, as a column."""
    if isinstance(value, list) and value and all(isinstance(e, sp.Expr) for e in value):
        return sp.ImmutableMatrix(value)
    matrix = as_matrix(value)
    if matrix is None or 1 not in matrix.shape:
        return None
    return matrix if matrix.cols == 1 else matrix.T


def _single(value: Any) -> Any:
    """The one element of a one-element list or 1x1 matrix; anything else as it is."""
    if isinstance(value, list) and len(value) == 1:
        return value[0]
    if isinstance(value, sp.MatrixBase) and value.shape == (1, 1):
        return value[0, 0]
    return value


def _named(value: Any) -> Any:
    """``kappa = tan(u)/rho`` written as an equation: the side that is not the lone name."""
    if isinstance(value, sp.Equality):
        if isinstance(value.lhs, sp.Symbol):
            return value.rhs
        if isinstance(value.rhs, sp.Symbol):
            return value.lhs
    return value


def _as_expression(value: Any, part: Part | None = None) -> sp.Expr | None:
    value = _named(_single(value))
    return value if isinstance(value, sp.Expr) else None


def _as_solution(value: Any, part: Part | None = None) -> sp.Expr | None:
    """An expression for the part's unknown: as it is, ``r = ...`` (a lone name on the left,
    or on the right with the unknown nowhere on the left), or an equation linear in the
    unknown, solved for it."""
    value = _single(value)
    if not isinstance(value, sp.Equality):
        return _as_expression(value)
    unknown = sp.Symbol(part.unknown) if part and part.unknown else None
    if isinstance(value.lhs, sp.Symbol):  # what it names (R for the radius, as in a paper)
        return value.rhs if isinstance(value.rhs, sp.Expr) else None
    if isinstance(value.rhs, sp.Symbol) and not (unknown and value.lhs.has(unknown)):
        return value.lhs if isinstance(value.lhs, sp.Expr) else None
    difference = value.lhs - value.rhs
    if unknown is None or not difference.has(unknown):
        return None
    try:
        poly = sp.Poly(difference, unknown)
    except sp.PolynomialError:
        return None
    if poly.degree() != 1:
        return None
    slope, rest = poly.all_coeffs()
    return sp.cancel(-rest / slope)


def as_integer(value: Any, part: Part | None = None) -> sp.Integer | None:
    """An integer, or a float that is a whole number."""
    if isinstance(value, sp.Integer):
        return value
    if isinstance(value, sp.Float) and float(value).is_integer():
        return sp.Integer(int(value))
    return None


def _as_number(value: Any, part: Part | None = None) -> sp.Expr | None:
    """A finite real number, exact (``sqrt(2)/2``) or not (``0.7071``)."""
    value = _as_expression(value)
    if value is None or not value.is_number or value.has(sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I):
        return None
    return value  # (whether it is real is asked under the judge's budget: it can be slow)


def _as_table(value: Any, part: Part | None = None) -> tuple[tuple[Any, ...], ...] | None:
    """A table of integers or of booleans (floats that are whole numbers count as integers)."""
    rows = _rows(value)
    if rows is None or not rows[0]:
        return None
    cells = [as_integer(e) if not isinstance(e, sp.logic.boolalg.BooleanAtom) else e
             for r in rows for e in r]
    if any(c is None for c in cells):
        return None
    width = len(rows[0])
    return tuple(tuple(cells[i:i + width]) for i in range(0, len(cells), width))


def _as_numbers(value: Any, part: Part | None = None) -> sp.ImmutableMatrix | None:
    """For a checked answer: numbers, as a vector or a matrix (a lone number as 1x1)."""
    got = _as_vector(value) or as_matrix(value)
    if got is None:
        single = _as_number(value)
        got = None if single is None else sp.ImmutableMatrix([[single]])
    if got is None or not all(_as_number(e) is not None for e in got):
        return None
    return got


# --------------------------------------------------------------------------- wording

def shape_words(value: Any) -> str:
    """How a value looks, for a message like "expected a 2x2 matrix, found a 3x2 matrix"."""
    if isinstance(value, sp.MatrixBase):
        return f"a {value.rows}x{value.cols} matrix"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if isinstance(value, str):
        return "text that is not an expression"
    if isinstance(value, sp.Equality):
        return "an equation"
    if isinstance(value, sp.Expr):
        return "a single expression"
    return "a value of another kind"


def _entries(n: int) -> str:
    return f"{n} {'entry' if n == 1 else 'entries'}"


def _matrix_words(want: Any, part: Part) -> str:
    return f"a {want.rows}x{want.cols} matrix"


def _vector_words(want: Any, part: Part) -> str:
    return f"a vector of {_entries(len(want))} (a list, a row or a column)"


def _equation_words(want: Any, part: Part) -> str:
    return f"an expression for {part.unknown} (or {part.unknown} = ...)"


def _table_words(want: Any, part: Part) -> str:
    rows = want.tolist() if isinstance(want, sp.MatrixBase) else want
    return f"a {len(rows)}x{len(rows[0])} table of integers (a matrix or a nested list)"


def _numbers_words(want: Any, part: Part) -> str:
    count = len(want) if isinstance(want, sp.MatrixBase) else 1
    return "a number" if count == 1 else f"{count} numbers (a list or a matrix)"


def _cell(row: int, col: int) -> str:
    return f"({row + 1},{col + 1})"


def _item(row: int, col: int) -> str:
    return f"entry {row + 1}"


def _whole(row: int, col: int) -> str:
    return ""


# --------------------------------------------------------------------------- comparing

def _same_integer(got: Any, want: Any, part: Part, checker: Callable | None) -> Outcome:
    if got == want:
        return Outcome(True)
    return Outcome(False, (EntryDiff(0, 0, got, want),))


def _same_number(got: Any, want: Any, part: Part, checker: Callable | None) -> Outcome:
    """Within the part's relative tolerance of the answer (absolute when the answer is 0)."""
    g, w = sp.N(got, 30), sp.N(want, 30)
    if not g.is_real:  # a complex number is no value of a real quantity, however near
        return Outcome(False, (EntryDiff(0, 0, got, want),))
    size = abs(w) if w != 0 else 1
    if abs(g - w) <= part.tolerance * size:
        note = f"within the tolerance of {part.tolerance:g}" if g != w else None
        return Outcome(True, notes=(note,) if note else ())
    return Outcome(False, (EntryDiff(0, 0, got, want),))


def _same_table(got: Any, want: Any, part: Part, checker: Callable | None) -> Outcome:
    """Exactly equal; a table of booleans is read as feasibility (an entry >= 0 is True)."""
    table = want.tolist() if isinstance(want, sp.MatrixBase) else [list(r) for r in want]
    booleans = all(isinstance(e, sp.logic.boolalg.BooleanAtom) for row in got for e in row)
    if booleans:
        table = [[sp.true if c >= 0 else sp.false for c in row] for row in table]
    notes = ("read as a table of feasible (True) / infeasible (False)",) if booleans else ()
    diff = tuple(EntryDiff(i, j, got[i][j], table[i][j], _cell(i, j))
                 for i in range(len(table)) for j in range(len(table[0]))
                 if got[i][j] != table[i][j])
    return Outcome(not diff, diff, notes)


def _checked(got: Any, want: Any, part: Part, checker: Callable | None) -> Outcome:
    """The reference's checker decides; its sentence is shown either way."""
    accepted, reason = checker(got)
    return Outcome(bool(accepted), details=(str(reason),) if reason else ())


def _table_shape(got: Any, want: Any) -> str | None:
    rows = want.tolist() if isinstance(want, sp.MatrixBase) else want
    if (len(got), len(got[0])) != (len(rows), len(rows[0])):
        return f"{len(got)}x{len(got[0])}"
    return None


def _matrix_shape(got: Any, want: Any) -> str | None:
    return None if got.shape == want.shape else shape_words(got)


def _vector_shape(got: Any, want: Any) -> str | None:
    return None if got.shape == want.shape else f"a vector of {_entries(len(got))}"


@dataclass(frozen=True)
class Kind:
    """One kind of answer.

    ``coerce(value, part)`` reads a student's value in the kind's form, or None when it is
    not of the kind; ``wanted(answer, part)`` says what a right answer looks like, from the
    reference answer ("a 2x2 matrix"); ``shape(got, answer)`` is None when a coerced value
    has the answer's shape, else what shape it has; ``place(row, col)`` names where a
    difference is.  A *symbolic* kind is compared as a matrix by the judge; the others by
    ``same(got, answer, part, checker)``.  ``structured`` kinds have entries enough to
    identify an answer by its value (a lone expression does not); the negation of a
    ``signed`` kind's answer is tried as the ``negated`` relation.
    """

    name: str
    noun: str  # "your {noun}" in a report
    coerce: Callable[[Any, Part | None], Any]
    wanted: Callable[[Any, Part], str]
    place: Callable[[int, int], str]
    shape: Callable[[Any, Any], str | None] = lambda got, want: None
    same: Callable[[Any, Any, Part, Callable | None], Outcome] | None = None
    structured: bool = False
    signed: bool = False  # a non-symbolic value whose negation is a known wrong answer

    @property
    def symbolic(self) -> bool:
        return self.same is None


KINDS: dict[str, Kind] = {kind.name: kind for kind in (
    Kind("matrix", "matrix", _as_matrix, _matrix_words, _cell,
         _matrix_shape, structured=True),
    Kind("vector", "vector", _as_vector, _vector_words, _item, _vector_shape,
         structured=True),
    Kind("expression", "expression", _as_expression, lambda w, p: "a single expression",
         _whole),
    Kind("equation", "expression", _as_solution, _equation_words, _whole),
    Kind("number", "number", _as_number, lambda w, p: "a number", _whole,
         same=_same_number, signed=True),
    Kind("integer", "value", as_integer, lambda w, p: "an integer", _whole,
         same=_same_integer),
    Kind("table", "table", _as_table, _table_words, _cell, _table_shape, same=_same_table),
    Kind("checked", "value", _as_numbers, _numbers_words, _item, _matrix_shape,
         same=_checked),
)}
"""Every kind an assignment may name, by name."""


def kind_of(part: Part) -> Kind:
    return KINDS[part.kind]


def coerce(part: Part, value: Any) -> Any:
    """The student's value in the form ``part``'s kind compares, or None.  Text is parsed as
    an expression first."""
    if isinstance(value, str):
        from autograder.sandbox.inside.codec import CodecError, parse_text

        try:
            value = parse_text(value)
        except CodecError:
            return None
    return KINDS[part.kind].coerce(value, part)


def as_compared(value: Any) -> sp.ImmutableMatrix:
    """A coerced value of a symbolic kind as the matrix the judge compares entry by entry."""
    if isinstance(value, sp.MatrixBase):
        return sp.ImmutableMatrix(value)
    return sp.ImmutableMatrix([[value]])
