"""What every kind of answer is made of: the :class:`Kind` a module defines, what a
comparison finds, and the ways of reading a student's value the kinds share.

A kind is one module of :mod:`autograder.judging.kinds` (or of an assignment's own folder)
defining ``KIND``, an instance of a :class:`Kind` subclass.  It holds all of the kind:

- its toml fields (:attr:`Kind.fields`) and their validation (:meth:`Kind.options`);
- coercion (:meth:`Kind.coerce`): how a student's value is read, or refused;
- wording: what a right answer looks like (:meth:`Kind.wanted`), what shape a value has
  (:meth:`Kind.shape`), how a place in it is named (:meth:`Kind.place`), its noun;
- comparison.  A :class:`Symbolic` kind is compared entry by entry, as a matrix, by the judge
  (under readings, specialisations and proofs), and sealed entry by entry into the kit's key.
  Any other kind compares itself with the reference's value (:meth:`Kind.same`), says what
  the key holds of that value (:meth:`Kind.seal`) and compares with that (:meth:`Kind.same_sealed`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from autograder.judging.lazy import sympy as sp


class KindError(ValueError):
    """A part's toml fields do not fit its kind; the message says why (the loader says
    where)."""


class Part(Protocol):
    """What a kind reads of a question part (:class:`autograder.authoring.assignment.Part`)."""

    name: str
    kind: str
    options: Mapping[str, Any]  # the kind's own fields, as its :meth:`Kind.options` made them


@dataclass(frozen=True)
class Context:
    """What a kind's own comparison may ask besides the two values: a ``function``-valued
    field of the part, loaded (a checker); the values bound to the question's other
    ``parts``, by part name, in their kinds' forms; and the symbols' declared ``domains``
    (:class:`autograder.judging.compare.Domain`, by name)."""

    function: Callable[[str], Callable[..., Any]]
    parts: Mapping[str, Any] = field(default_factory=dict)
    domains: Mapping[str, Any] = field(default_factory=dict)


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
    """What a kind's own comparison found (``correct`` None: it cannot decide, and a person
    will, told its ``details``)."""

    correct: bool | None
    diff: tuple[EntryDiff, ...] = ()
    notes: tuple[str, ...] = ()  # how it was read: "a table of feasible (True) / ..."
    details: tuple[str, ...] = ()  # the checker's sentence
    staff: tuple[str, ...] = ()  # for course staff only (a written answer's rubric)


class Kind:
    """One kind of answer; a module's ``KIND`` is an instance of a subclass.

    ``structured`` kinds have entries enough to identify an answer by its value (a lone
    expression does not); the negation of a ``signed`` kind's answer is tried as the
    ``negated`` relation; a ``tabular`` value is shown as a table of cells.
    """

    name: str = ""
    noun: str = "value"  # "your {noun}" in a report
    refused: str = "Not the expected answer"  # what a report says of a wrong one
    symbolic: bool = False
    structured: bool = False
    signed: bool = False
    tabular: bool = False
    joint: bool = False  # its comparison sees the values bound to the question's other parts
    textual: bool = False  # its answer is prose, found in the hand-in's text, not a value
    needs_reference: bool = True  # a reference function computes its answer
    fields: tuple[str, ...] = ()  # the toml keys it takes beyond every part's own
    functions: tuple[str, ...] = ()  # which of them name a "module:function"

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        """The part's options from its toml ``table``, validated; ``function(key)`` checks a
        ``module:function`` field and returns it.  Raise :class:`KindError` to refuse."""
        return {}

    def read(self, value: Any, part: Part, aliases: Mapping[str, tuple[str, ...]]) -> Any:
        """A student's value as the judge reads it before coercing it (``aliases``: the
        assignment's names for each symbol)."""
        return value

    def coerce(self, value: Any, part: Part) -> Any:
        """The student's value in the kind's form, or None when it is not of the kind."""
        raise NotImplementedError

    def wanted(self, answer: Any, part: Part) -> str:
        """What a right answer looks like, from the reference's ("a 2x2 matrix")."""
        raise NotImplementedError

    def shape(self, got: Any, answer: Any) -> str | None:
        """None when a coerced value has the answer's shape, else what shape it has."""
        return None

    def place(self, row: int, col: int) -> str:
        """How the report names a difference at (row, col): "(2,3)", "entry 2", or ""."""
        return ""

    def trivial(self, got: Any, part: Part) -> str | None:
        """Why a value that compares right is no answer all the same, or None."""
        return None

    # ----------------------------------------------------------- kinds that are not symbolic

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        """Compare a coerced value with the reference's answer (or a catalogued mistake)."""
        raise NotImplementedError

    sealable = True  # the key can hold its answers (:meth:`seal`)

    def kit_default(self, options: Mapping[str, Any]) -> str:
        """Whether the student kit checks a part of this kind (``"check"``) or leaves it to
        be judged at hand-in (``"hidden"``) when the toml does not say."""
        return "check" if self.sealable else "hidden"

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> dict | None:
        """What the kit's key holds of a reference value (``seal`` hashes, see
        :class:`autograder.judging.hashing.Seal`), or None when the kit cannot judge the
        kind (it needs the reference: the answer is judged at hand-in)."""
        raise NotImplementedError

    def same_sealed(self, got: Any, sealed: dict, seal: Any, context: str,
                    part: Part) -> Outcome:
        """:meth:`same`, against what :meth:`seal` kept."""
        raise NotImplementedError

    def outline(self, value: Any) -> Any:
        """What the key keeps of a coerced answer's form (JSON): a matrix's or a nested
        list's shape, None for a single value."""
        if isinstance(value, sp.MatrixBase):
            return list(value.shape)
        return [len(value), len(value[0])] if isinstance(value, (list, tuple)) else None

    def stand_in(self, outline: Any) -> Any:
        """A value of the answer's form from its :meth:`outline`, for the kit's wording and
        shape checks: zeros of its shape, or a placeholder symbol."""
        return sp.zeros(*outline) if outline else sp.Symbol("sealed")

    def check_example(self, answer: Any, part: Part, context: Context) -> str | None:
        """Why the reference's own answer is no right answer of the part, or None."""
        return None

    def __reduce__(self) -> tuple:  # a kind is its module's KIND, wherever it is sent
        return _kind_of_module, (type(self).__module__,)


def _kind_of_module(module: str) -> Kind:
    import sys

    return sys.modules[module].KIND


class Symbolic(Kind):
    """A kind compared entry by entry, as a matrix of expressions, by the judge: under the
    assignment's symbol readings and specialisations, proved equal or not, diagnosed
    against the mistake catalogue and the structural relations; the key seals it entry by
    entry."""

    symbolic = True


# --------------------------------------------------------------------------- reading values

def rows(value: Any) -> list[list[Any]] | None:
    """A matrix or a rectangular nested list as a list of rows."""
    if isinstance(value, sp.MatrixBase):
        return value.tolist()
    if isinstance(value, list) and value and all(isinstance(r, list) for r in value):
        if len({len(r) for r in value}) == 1:
            return value
    return None


def as_matrix(value: Any) -> Any:
    """A matrix, or a rectangular nested list of expressions, as a matrix; else None."""
    found = rows(value)
    if found is None or not found[0] or not all(isinstance(e, sp.Expr)
                                                for r in found for e in r):
        return None
    return sp.ImmutableMatrix(found)


def flat(value: Any) -> bool:
    """Whether ``value`` is a flat, non-empty list of expressions."""
    return isinstance(value, list) and bool(value) and all(isinstance(e, sp.Expr)
                                                            for e in value)


def single(value: Any) -> Any:
    """The one element of a one-element list or 1x1 matrix; anything else as it is."""
    if isinstance(value, list) and len(value) == 1:
        return value[0]
    if isinstance(value, sp.MatrixBase) and value.shape == (1, 1):
        return value[0, 0]
    return value


def named(value: Any) -> Any:
    """``kappa = tan(u)/rho`` written as an equation: the side that is not the lone name."""
    if isinstance(value, sp.Equality):
        if isinstance(value.lhs, sp.Symbol):
            return value.rhs
        if isinstance(value.rhs, sp.Symbol):
            return value.lhs
    return value


def as_expression(value: Any) -> Any:
    value = named(single(value))
    return value if isinstance(value, sp.Expr) else None


def as_integer(value: Any) -> Any:
    """An integer, or a float that is a whole number."""
    if isinstance(value, sp.Integer):
        return value
    if isinstance(value, sp.Float) and float(value).is_integer():
        return sp.Integer(int(value))
    return None


def as_number(value: Any) -> Any:
    """A finite number, exact (``sqrt(2)/2``) or not (``0.7071``); whether it is real is
    asked under the judge's budget, since it can be slow."""
    value = as_expression(value)
    if value is None or not value.is_number or value.has(sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I):
        return None
    return value


def as_compared(value: Any) -> Any:
    """A coerced value of a symbolic kind as the matrix the judge compares entry by entry."""
    if isinstance(value, sp.MatrixBase):
        return sp.ImmutableMatrix(value)
    return sp.ImmutableMatrix([[value]])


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


def entries(n: int) -> str:
    return f"{n} {'entry' if n == 1 else 'entries'}"


def cell(row: int, col: int) -> str:
    return f"({row + 1},{col + 1})"


def item(row: int, col: int) -> str:
    return f"entry {row + 1}"


def same_shape(got: Any, want: Any) -> str | None:
    """A matrix's shape check: None when it is the answer's."""
    return None if got.shape == want.shape else shape_words(got)
