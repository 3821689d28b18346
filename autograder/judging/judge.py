"""Stage 3, judge: is a student's answer the reference answer, however it is written?

Equivalence is decided entry by entry.  Both sides are evaluated exactly at random rational
points first: a nonzero difference there proves the entries differ.  Entries that agree at
every point are then proved equal by ``cancel`` (rational functions) or ``simplify`` under a
time budget; what neither proves nor refutes is *undecided* and the question goes to a human
("needs-review"), never to a silent wrong.

Before comparing, the student's symbols may be *read* through the assignment's aliases (paper
notation: r for the half-width and R for the fingertip radius), accepted specialisations
(``link = 1``) are applied, and floats are rationalised.  Every one of these that was
needed is reported.  A wrong answer is diagnosed against the generated mistake catalog and
against structural relations to the right answer.  What each kind of answer accepts, and how
the kinds that are not compared symbolically compare, is :mod:`autograder.judging.kinds`.
"""

from __future__ import annotations

import random
import secrets
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from itertools import product
from typing import TYPE_CHECKING, Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question, Step
from autograder.budget import Deadline, OverBudget, oversized
from autograder.sandbox.inside.codec import CodecError, parse_text
from autograder.judging.kinds import (EntryDiff, Outcome, as_compared, as_matrix, coerce, kind_of,
                              shape_words)

if TYPE_CHECKING:
    from autograder.authoring.catalogue import Expected

POINTS = 3
SIMPLIFY_BUDGET_S = 2.0  # one entry's proof
QUESTION_BUDGET_S = 10.0  # everything done with one question's candidates, diagnosis included
FLOAT_TOLERANCE = sp.Rational(1, 10**12)
MAX_READINGS = 64


@dataclass(frozen=True)
class Comparison:
    """The outcome of comparing two equally shaped matrices entry by entry."""

    equal: bool | None  # None: undecided
    differing: tuple[tuple[int, int], ...] = ()
    undecided: tuple[tuple[int, int], ...] = ()
    inexact: bool = False  # equal only within the float tolerance


@dataclass(frozen=True)
class Verdict:
    """The judgement of one part of one question."""

    qid: str
    part: str
    status: str  # correct | incorrect | needs-review | missing | error
    credit: float = 0.0
    mistakes: tuple[str, ...] = ()
    details: tuple[str, ...] = ()  # sentences that refine the mistakes (a substitution)
    revealing: tuple[str, ...] = ()  # ones from which the expected value follows (a factor)
    notes: tuple[str, ...] = ()  # readings, specialisations, floats used to accept
    reading: dict[str, str] = field(default_factory=dict)
    diff: tuple[EntryDiff, ...] = ()
    shape_problem: str | None = None


# --------------------------------------------------------------------------- equivalence

def _has_float(expr: sp.Basic) -> bool:
    return any(isinstance(a, sp.Float) for a in sp.preorder_traversal(expr))


def rationalise(value: sp.Basic) -> sp.Basic:
    """Replace each float by the simple rational within relative 1e-12 of it, if any."""
    floats = {a for a in sp.preorder_traversal(value) if isinstance(a, sp.Float)}
    swap = {}
    for f in floats:
        q = sp.Rational(str(f)).limit_denominator(10**9)
        if abs(q - sp.Rational(str(f))) <= FLOAT_TOLERANCE * max(abs(q), 1):
            swap[f] = q
    return value.xreplace(swap) if swap else value


def _random_points(symbols: set[sp.Symbol], seed: int) -> list[dict]:
    rng = random.Random(seed)
    ordered = sorted(symbols, key=lambda s: s.name)
    return [{s: sp.Rational(rng.randint(10**6, 10**7), rng.randint(10**6, 2 * 10**6))
             for s in ordered} for _ in range(POINTS)]


def _zero_at_point(value: sp.Expr, scale: sp.Expr | None) -> bool | None:
    """Is an evaluated difference zero?  None when the point cannot tell (a pole, or a
    value too small to call nonzero without a proof).  ``scale`` turns on the float test."""
    if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        return None
    if value.is_Rational:
        return value == 0
    number = sp.N(value, 40)
    if not number.is_number:
        return None
    if scale is not None:
        return bool(abs(number) <= FLOAT_TOLERANCE * scale)
    return False if abs(number) > sp.Float("1e-30") else None


def _scale(want: sp.MatrixBase, point: dict) -> list[sp.Expr]:
    """What each entry's float error is measured against at ``point``: the entry's own size,
    or for an entry that should be 0 the size of the whole matrix (rounding noise)."""
    sizes = [abs(sp.N(e.xreplace(point), 20)) for e in want]
    sizes = [s if s.is_number else sp.Integer(0) for s in sizes]
    whole = max(sizes + [sp.Integer(1)])
    return [s if s != 0 else whole for s in sizes]


def _prove_zero(diff: sp.Expr) -> bool | None:
    """True if ``diff`` is provably 0, None if the proof ran out of time or tools."""
    deadline = Deadline(SIMPLIFY_BUDGET_S)
    try:
        with deadline:
            if diff.is_rational_function():
                return sp.cancel(diff) == 0
            return True if sp.simplify(diff) == 0 else None
    except OverBudget as error:
        if not deadline.expired(error):
            raise
        return None


def compare(got: sp.MatrixBase, want: sp.MatrixBase, *, seed: int = 0,
            prove: bool = True) -> Comparison:
    """Compare two matrices of one shape; ``prove=False`` trusts agreement at the points.

    Entries are evaluated exactly at random rational points; with floats in ``got`` a
    difference within 1e-12 of the expected matrix's size counts as zero, and since such a
    comparison is never proved, it is also made at points drawn afresh each time.
    """
    inexact = _has_float(got)
    symbols = set(got.free_symbols) | set(want.free_symbols)
    points = _random_points(symbols, seed)
    if inexact:  # never proved, so also at points no hand-in can know in advance
        points += _random_points(symbols, secrets.randbits(64))
    pending = [i for i in range(len(want)) if got[i] != want[i]]
    differing: set[int] = set()
    for point in points:
        scale = _scale(want, point) if inexact else None
        for i in pending:
            size = scale[i] if scale else None
            if _zero_at_point((got[i] - want[i]).xreplace(point), size) is False:
                differing.add(i)
        pending = [i for i in pending if i not in differing]
        if not pending:
            break
    undecided = []
    if prove and not inexact:
        undecided = [i for i in pending if _prove_zero(got[i] - want[i]) is not True]
    if differing:
        return Comparison(False, _cells(differing, want.cols), _cells(undecided, want.cols),
                          inexact)
    if undecided:
        return Comparison(None, (), _cells(undecided, want.cols), inexact)
    return Comparison(True, inexact=inexact)


def _cells(indices: set[int] | list[int], cols: int) -> tuple[tuple[int, int], ...]:
    return tuple(divmod(i, cols) for i in sorted(indices))


def matches(got: sp.MatrixBase, want: sp.MatrixBase, seed: int = 0) -> bool:
    """Quick test of a relation (used for diagnosis): equal at the random points."""
    return got.shape == want.shape and compare(got, want, seed=seed, prove=False).equal is True


# --------------------------------------------------------------------------- readings

def readings(student: set[str], reference: set[str],
             aliases: dict[str, tuple[str, ...]]) -> list[dict[str, str]]:
    """One-to-one maps of the student's symbol names onto reference names, most literal first.

    Each student symbol may stand for itself or for any reference symbol whose alias list
    holds its name.  Maps sending a symbol outside the reference (and its aliases' keys) are
    only kept for the literal reading.
    """
    names = sorted(student)
    options = []
    for name in names:
        choices = [name] if name in reference or name not in _alias_names(aliases) else []
        choices += [ref for ref, alias in aliases.items() if name in alias and ref != name]
        options.append(choices or [name])
    found = []
    for combo in product(*options):
        if len(set(combo)) != len(combo):
            continue
        found.append(dict(zip(names, combo)))
        if len(found) >= MAX_READINGS:
            break
    found.sort(key=lambda m: sum(k != v for k, v in m.items()))
    return found


def _alias_names(aliases: dict[str, tuple[str, ...]]) -> set[str]:
    return {n for names in aliases.values() for n in names}


def apply_reading(value: sp.MatrixBase, reading: dict[str, str]) -> sp.MatrixBase:
    swap = {sp.Symbol(k): sp.Symbol(v) for k, v in reading.items() if k != v}
    return value.xreplace(swap) if swap else value


def _specialised(value: str) -> sp.Expr:
    """The value of a specialisation ``s = v``: a symbol (``ka``) or a number (``1``)."""
    return sp.Symbol(value) if value.isidentifier() else sp.Rational(value)


def specialised(value: sp.MatrixBase, rules: tuple[tuple[str, str], ...],
                applied: tuple[int, ...]) -> sp.MatrixBase:
    """``value`` with the specialisations ``rules[k]`` for each ``k`` in ``applied``, in turn."""
    for k in applied:
        name, replacement = rules[k]
        value = value.xreplace({sp.Symbol(name): _specialised(replacement)})
    return value


def specialisation(rules: tuple[tuple[str, str], ...],
                   got_symbols: Callable[[tuple[int, ...]], set[str]],
                   want_symbols: Callable[[tuple[int, ...]], set[str]]) -> tuple[int, ...]:
    """Which accepted specialisations ``s = v`` apply, by index: each in turn, unless both
    sides keep ``s`` general (or neither has it).  ``*_symbols(applied)`` are the names in
    each side with the rules ``applied`` so far."""
    applied: tuple[int, ...] = ()
    for k, (name, _) in enumerate(rules):
        if (name in got_symbols(applied)) != (name in want_symbols(applied)):
            applied += (k,)
    return applied


def rule_notes(rules: tuple[tuple[str, str], ...], applied: tuple[int, ...]) -> list[str]:
    return [f"{rules[k][0]} = {rules[k][1]}" for k in applied]


def names(value: sp.MatrixBase) -> set[str]:
    return {s.name for s in value.free_symbols}


def specialise(got: sp.MatrixBase, want: sp.MatrixBase,
               rules: tuple[tuple[str, str], ...]) -> tuple[sp.MatrixBase, sp.MatrixBase, list]:
    """Apply each accepted specialisation ``s = v`` unless both sides keep ``s`` general."""
    applied = specialisation(rules, lambda a: names(specialised(got, rules, a)),
                             lambda a: names(specialised(want, rules, a)))
    return (specialised(got, rules, applied), specialised(want, rules, applied),
            rule_notes(rules, applied))


# --------------------------------------------------------------------------- judging

def _reading_note(reading: dict[str, str]) -> list[str]:
    moved = {k: v for k, v in reading.items() if k != v}
    if not moved:
        return []
    return ["read " + ", ".join(f"{k} as {v}" for k, v in sorted(moved.items()))]


def oriented(value: Any, part: Part, assignment: Assignment) -> Any:
    """``Eq(w, r)`` read as ``Eq(r, w)`` when ``r`` is the unknown the answer solves for and
    ``w`` is no name of it (``Eq(R, r)``, with R for the radius as in the paper, stays)."""
    unknown = part.unknown
    if isinstance(value, str) and unknown:
        try:
            value = parse_text(value)
        except CodecError:
            return value
    names = {unknown, *assignment.aliases.get(unknown or "", ())}
    if (unknown and isinstance(value, sp.Equality) and value.rhs == sp.Symbol(unknown)
            and not (value.lhs.is_Symbol and value.lhs.name in names)):
        return sp.Eq(value.rhs, value.lhs, evaluate=False)
    return value


def places(part: Part, cells: Any) -> str:
    """Where in ``part``'s answer the ``(row, col)`` cells are, as the report says it."""
    named = [kind_of(part).place(i, j) for i, j in cells]
    return ", ".join(n for n in named if n)


def screen(value: Any, question: Question, part: Part, assignment: Assignment,
           want: Any) -> tuple[Verdict | None, Any]:
    """What is decided before any comparison with the answer ``want`` (which only its shape
    and kind are read of): a value too large to judge, or not of the part's kind or shape, is
    a verdict; any other is returned in the kind's form."""
    value = oriented(value, part, assignment)
    too_big = oversized(value)
    if too_big:
        return Verdict(question.id, part.name, "needs-review",
                       notes=(f"the answer is too large to judge safely: {too_big}",)), None
    kind = kind_of(part)
    got = coerce(part, value)
    found = shape_words(value) if got is None else kind.shape(got, want)
    if found:
        return Verdict(question.id, part.name, "incorrect",
                       shape_problem=f"expected {kind.wanted(want, part)}, found {found}"), None
    return None, got


def accept(value: Any, question: Question, part: Part, assignment: Assignment,
           expected: Expected, *, seed: int = 0, literal: bool = False) -> Verdict | None:
    """The verdict on ``value`` when it needs no diagnosis: correct, undecided, or of the wrong
    shape or kind.  None means it is a wrong answer of the right shape (see :func:`diagnose`).
    ``literal`` reads every symbol as itself (no aliases).
    """
    want_raw = expected.answer(question.id, part.name)
    refused, got_raw = screen(value, question, part, assignment, want_raw)
    if refused:
        return refused
    kind = kind_of(part)
    if not kind.symbolic:
        return _judge_by_kind(got_raw, want_raw, question, part, assignment, expected)
    want = as_compared(want_raw)
    got = as_compared(got_raw)
    if zeros_missed(got, want, question):
        return None  # a 0 where the answer has none: no reading makes it right
    found = _equal_under_readings(got, want, question, assignment, expected, seed=seed,
                                  literal=literal)
    if found is None:
        return None
    result, reading, notes = found
    if result.equal is None:
        return undecided(question, part, result.undecided)
    return Verdict(question.id, part.name, "correct", 1.0, notes=tuple(notes),
                   reading={k: v for k, v in reading.items() if k != v})


def undecided(question: Question, part: Part, cells: Any) -> Verdict:
    """The verdict on a value neither proved equal to the answer nor shown to differ."""
    where = places(part, cells)
    what = f"entries {where} agree" if where else "it agrees"
    return Verdict(question.id, part.name, "needs-review",
                   notes=(f"{what} at random points but could not be proved equal in time; "
                          "a person will check them",))


def zeros_missed(got: sp.MatrixBase, want: sp.MatrixBase, question: Question) -> int:
    """How many entries are a literal 0 in ``got`` where ``want`` (specialised as the question
    allows) has none.  No reading of symbols and no specialisation turns such an entry right,
    so this cheap count rules values out before the costly comparisons."""
    rules = {sp.Symbol(n): _specialised(v) for n, v in question.specialisations}
    return sum(1 for g, w in zip(got, want) if g == 0 and w.xreplace(rules) != 0)


def _equal_under_readings(got: sp.MatrixBase, want: sp.MatrixBase, question: Question,
                          assignment: Assignment, expected: Expected, *, seed: int = 0,
                          prove: bool = True, literal: bool = False
                          ) -> tuple[Comparison, dict[str, str], list[str]] | None:
    """The first reading, specialisation and float treatment under which ``got`` equals
    ``want`` (or, failing that, is undecided), with the notes that say what was used."""
    # Floats are tried rationalised first (0.5 -> 1/2), then as they are, within 1e-12.
    candidates = [(rationalise(got), "floats read as exact rationals (within 1e-12)")]
    if _has_float(got):
        candidates.append((got, "floats equal the exact answer within a relative 1e-12"))
    student = {s.name for s in got.free_symbols}
    known = set(expected.symbols) | {s.name for s in want.free_symbols}
    undecided = None
    options = [{n: n for n in student}] if literal else readings(student, known,
                                                                   assignment.aliases)
    for reading in options:
        for candidate, float_note in candidates:
            g, w, applied = specialise(apply_reading(candidate, reading), want,
                                       question.specialisations)
            result = compare(g, w, seed=seed, prove=prove)
            notes = _reading_note(reading) + [f"accepted {a}" for a in applied]
            notes += [float_note] if _has_float(got) else []
            if result.equal:
                return result, reading, notes
            if result.equal is None and undecided is None:
                undecided = result, reading, notes
    return undecided


def judge_part(value: Any, question: Question, part: Part, assignment: Assignment,
               expected: Expected, *, seed: int = 0) -> Verdict:
    """Judge one bound value against the reference answer of ``part``."""
    return (accept(value, question, part, assignment, expected, seed=seed)
            or _diagnose_value(value, question, part, assignment, expected, seed=seed))


def _diagnose_value(value: Any, question: Question, part: Part, assignment: Assignment,
                    expected: Expected, *, seed: int = 0) -> Verdict:
    """:func:`diagnose` of a value that :func:`accept` left undecided (a wrong matrix)."""
    want = as_compared(expected.answer(question.id, part.name))
    return diagnose(as_compared(coerce(part, value)), want, question, part, assignment,
                    expected, seed=seed)


@dataclass(frozen=True)
class StepCheck:
    """A student's value of one intermediate step against the reference's."""

    right: bool
    entries: tuple[tuple[int, int], ...] = ()  # 0-based, where it differs
    got: tuple[Any, ...] = ()  # the student's entries there
    expected: tuple[Any, ...] = ()  # the reference's (for staff only)
    notes: tuple[str, ...] = ()  # the reading used: transpose, link = 1, r as w
    shape_problem: str | None = None


def check_step(value: Any, want: Any, question: Question, assignment: Assignment,
               expected: Expected, *, transpose: bool = False) -> StepCheck | None:
    """Compare a student's intermediate with the reference's; None if it is not a matrix.

    Agreement at the random points is taken as equality (a step is evidence, not a grade).
    With ``transpose`` the transposed value is an accepted way of writing the step.
    """
    got = as_matrix(value)
    if got is None:
        return None
    want = as_compared(want)
    forms = [(got, [])] + ([(got.T, ["read as its transpose"])] if transpose else [])
    for form, note in forms:
        if form.shape == want.shape:
            found = _equal_under_readings(form, want, question, assignment, expected,
                                          prove=False)
            if found is not None and found[0].equal:
                return StepCheck(True, notes=tuple(note + found[2]))
    same = [(form, note) for form, note in forms if form.shape == want.shape]
    if not same:
        return StepCheck(False, shape_problem=f"is {shape_words(got)}, where "
                                              f"a {want.rows}x{want.cols} matrix belongs")
    form, note = same[0]
    g, w, reading = _primary(form, want, assignment, expected, question)
    cells = compare(g, w, prove=False).differing
    return StepCheck(False, cells, tuple(g[c] for c in cells), tuple(w[c] for c in cells),
                     tuple(note + _reading_note(reading)))


def _primary(got: sp.MatrixBase, want: sp.MatrixBase, assignment: Assignment,
             expected: Expected, question: Question) -> tuple[sp.MatrixBase, sp.MatrixBase,
                                                              dict[str, str]]:
    """The reading used to explain a wrong answer: the first that lands inside this
    question's symbols, else inside any answer's, else the literal one."""
    student = {s.name for s in got.free_symbols}
    own = {s.name for s in want.free_symbols} | {name for name, _ in question.specialisations}
    options = readings(student, set(expected.symbols) | own, assignment.aliases)
    best = next((r for r in options if set(r.values()) <= own),
                next((r for r in options if set(r.values()) <= expected.symbols), options[0]))
    g, w, _ = specialise(apply_reading(rationalise(got), best), want, question.specialisations)
    return g, w, best


def diagnose(got: sp.MatrixBase, want: sp.MatrixBase, question: Question, part: Part,
             assignment: Assignment, expected: Expected, *, seed: int = 0) -> Verdict:
    """Name what a wrong answer came from: catalog entries first, then structural relations."""
    g, w, reading = _primary(got, want, assignment, expected, question)
    codes: list[str] = []
    details: list[str] = []
    revealing: list[str] = []

    def add(*found: str) -> None:
        codes.extend(c for c in found if c not in codes)

    for entry in expected.catalog(question.id, part.name):
        target = as_compared(entry.value)
        target = specialise(g, target, question.specialisations)[1]
        if matches(g, target, seed):
            add(*entry.codes)
    computed = list(codes)  # what the reference, recomputed with a mistake, explains
    code = assignment.relation_code
    if code("negated") and matches(g, -w, seed):
        add(code("negated"))
    if code("transposed") and w != w.T and matches(g, w.T, seed):
        add(code("transposed"))
    factor = _constant_factor(g, w) if code("scaled") else None
    if factor is not None:
        add(code("scaled"))
        revealing.append(f"the factor is {factor}")
    swapped = code("symbol-swap")
    if swapped and (not codes or swapped in codes):
        swap = _substitution(g, w, expected)
        if swap:
            add(swapped)
            details.append(f"{swap[1]} stands where {swap[0]} belongs")
    missing = sorted(s.name for s in w.free_symbols - g.free_symbols)
    numbers_for_symbols = any(x.is_number and x != 0 and y.free_symbols for x, y in zip(g, w))
    if code("numbers-for-symbols") and not codes and missing and numbers_for_symbols:
        add(code("numbers-for-symbols"))
        details.append("missing symbols: " + ", ".join(missing))
    credit = _credit(question, computed or codes)
    return Verdict(question.id, part.name, "incorrect", credit, tuple(codes), tuple(details),
                   tuple(revealing), tuple(_reading_note(reading)),
                   {k: v for k, v in reading.items() if k != v}, _entry_diff(g, w, part, seed))


def _credit(question: Question, codes: list[str]) -> float:
    """The partial credit for a wrong answer named by ``codes``: the least any of them is
    granted.  A relation that only describes what a computed mistake did (the inward normal
    negates K) is left out by the caller."""
    return min((question.partial.get(c, 0.0) for c in codes), default=0.0)


def _entry_diff(got: sp.MatrixBase, want: sp.MatrixBase, part: Part,
                seed: int = 0) -> tuple[EntryDiff, ...]:
    """The entries where ``got`` differs from ``want`` at the random points."""
    place = kind_of(part).place
    return tuple(EntryDiff(i, j, got[i, j], want[i, j], place(i, j))
                 for i, j in compare(got, want, seed=seed, prove=False).differing)


def few_entries(want: sp.MatrixBase) -> int:
    """How many entries a value may be off and still count as a near variant of ``want``: a
    quarter of its nonzero entries, at least one."""
    return max(1, sum(1 for e in want if e != 0) // 4)


def _constant_factor(got: sp.MatrixBase, want: sp.MatrixBase) -> sp.Expr | None:
    for g, w in zip(got, want):
        if w != 0 and g != 0:
            factor = sp.cancel(g / w)
            if (factor.free_symbols or factor in (1, -1, 0) or not factor.is_number
                    or factor.has(sp.nan, sp.zoo, sp.oo, -sp.oo)):
                return None
            return factor if matches(got, factor * want) else None
    return None


def _substitution(got: sp.MatrixBase, want: sp.MatrixBase,
                  expected: Expected) -> tuple[str, str] | None:
    pool = sorted({*expected.symbols, *(s.name for s in got.free_symbols)})
    for old in sorted(s.name for s in want.free_symbols):
        for new in pool:
            if new != old and matches(got, want.xreplace({sp.Symbol(old): sp.Symbol(new)})):
                return old, new
    return None


def _judge_by_kind(got: Any, want: Any, question: Question, part: Part,
                   assignment: Assignment, expected: Expected) -> Verdict:
    """A kind that is not compared symbolically: its own comparison decides, and a wrong
    answer is named by the catalog entries (and, for a number, the negation) it equals."""
    kind = kind_of(part)
    checker = expected.checker(question.id, part.name) if part.checker else None
    outcome = _outcome(got, want, part, checker)
    if outcome.correct:
        return Verdict(question.id, part.name, "correct", 1.0, details=outcome.details,
                       notes=outcome.notes)
    codes: list[str] = []
    for entry in expected.catalog(question.id, part.name):
        target = kind.coerce(entry.value, part)
        if target is not None and kind.shape(got, target) is None and \
                _outcome(got, target, part, checker).correct:
            codes.extend(c for c in entry.codes if c not in codes)
    computed = list(codes)
    negated = assignment.relation_code("negated")
    if negated and kind.signed and _outcome(got, -want, part, checker).correct:
        codes.append(negated)
    credit = _credit(question, computed or codes)
    diff = tuple(replace(d, place=kind.place(d.row, d.col)) for d in outcome.diff)
    return Verdict(question.id, part.name, "incorrect", credit, tuple(codes), outcome.details,
                   notes=outcome.notes, diff=diff)


def _outcome(got: Any, want: Any, part: Part, checker: Callable | None) -> Outcome:
    """The kind's comparison; a checker that fails is the assignment's problem, said so."""
    try:
        return kind_of(part).same(got, want, part, checker)
    except OverBudget:
        raise
    except Exception as exc:  # the instructor's checker: say how it failed
        raise CheckerFailed(f"the assignment's checker failed on this value "
                            f"({type(exc).__name__}: {str(exc)[:200]})") from None


class CheckerFailed(ValueError):
    """A reference checker raised on a student's value: a person decides."""


class Judgements:
    """The table of verdicts of a submission's candidate values against the question parts
    they could answer, each computed once: binding reads it to choose, scoring reuses it.

    Candidates are keyed by their index in the capture.  ``accepted`` is the cheap half (is
    it right?); ``verdict`` adds the diagnosis of a wrong answer.  Everything done for one
    question shares one time budget (:meth:`within`): past it, the verdict is needs-review.
    """

    def __init__(self, assignment: Assignment, expected: Expected,
                 budget_s: float = QUESTION_BUDGET_S) -> None:
        self.assignment, self.expected = assignment, expected
        self.budget_s = budget_s
        self._accepted: dict[tuple[int, str, str], Verdict | None] = {}
        self._full: dict[tuple[int, str, str], Verdict] = {}
        self._spent: dict[str, float] = {}
        self._fits: dict[tuple[int, str, str], bool] = {}
        self._coerced: dict[tuple[int, str, str | None], Any] = {}
        self._too_big: dict[int, bool] = {}
        self._steps: dict[tuple[int, str, str, str], StepCheck | None] = {}

    def within(self, qid: str, work: Callable[[], Any], fallback: Callable[[str], Any]) -> Any:
        """``work()`` under what is left of question ``qid``'s budget; else ``fallback(why)``.

        A student's expression that sympy cannot work on (it raises) costs only this
        question, in the same way."""
        left = self.budget_s - self._spent.get(qid, 0.0)
        if left <= 0:
            return fallback(self._late)
        deadline, started = Deadline(left), time.monotonic()
        try:
            with deadline:
                return work()
        except OverBudget as error:
            if not deadline.expired(error):
                raise
            self._spent[qid] = self.budget_s
            return fallback(self._late)
        except CheckerFailed as error:
            return fallback(str(error))
        except (ArithmeticError, ValueError, TypeError, AttributeError, RecursionError,
                sp.PolynomialError, MemoryError) as error:
            return fallback(f"sympy could not work on it ({type(error).__name__})")
        finally:
            self._spent[qid] = self._spent.get(qid, 0.0) + time.monotonic() - started

    @property
    def _late(self) -> str:
        return f"judging it took longer than the {self.budget_s:g} s this question may take"

    def _over(self, question: Question, part: Part, why: str) -> Verdict:
        return Verdict(question.id, part.name, "needs-review",
                       notes=(f"{why}; a person will check it",))

    def accepted(self, key: int, value: Any, question: Question, part: Part) -> Verdict | None:
        slot = (key, question.id, part.name)
        if slot not in self._accepted:
            self._accepted[slot] = self.within(
                question.id,
                lambda: self._accept(value, question, part),
                lambda why: self._over(question, part, why))
        return self._accepted[slot]

    # What follows compares with the reference; the sealed kit's table overrides exactly these.
    def _accept(self, value: Any, question: Question, part: Part, *,
                literal: bool = False) -> Verdict | None:
        return accept(value, question, part, self.assignment, self.expected, literal=literal)

    def _differences(self, value: Any, question: Question, part: Part) -> tuple[EntryDiff, ...]:
        return _entry_diff(as_compared(coerce(part, value)),
                           as_compared(self.expected.answer(question.id, part.name)), part)

    def _diagnose(self, value: Any, question: Question, part: Part) -> Verdict:
        return _diagnose_value(value, question, part, self.assignment, self.expected)

    def _near(self, value: Any, question: Question, part: Part) -> bool:
        got, want, _ = specialise(rationalise(as_compared(coerce(part, value))),
                                  as_compared(self.expected.answer(question.id, part.name)),
                                  question.specialisations)
        if any(compare(got, w, prove=False).equal for w in (-want, want.T)):
            return True
        if _constant_factor(got, want) is not None:
            return True
        return len(compare(got, want, prove=False).differing) <= few_entries(want)

    def _check_step(self, value: Any, want: Any, step: Step, question: Question,
                    part: Part) -> StepCheck | None:
        return check_step(value, want, question, self.assignment, self.expected,
                          transpose=step.transpose)

    def answer_names(self, question: Question, part: Part) -> set[str]:
        """The names of the symbols in ``part``'s answer."""
        return names(as_compared(self.expected.answer(question.id, part.name)))

    def literally(self, value: Any, question: Question, part: Part) -> Verdict:
        """The verdict with every symbol read as itself, when the hand-in gives no ground for
        reading a scalar answer's symbols otherwise."""
        def literal() -> Verdict:
            found = self._accept(value, question, part, literal=True)
            if found is not None:
                return found
            return Verdict(question.id, part.name, "incorrect",
                           diff=self._differences(value, question, part))

        return self.within(question.id, literal, lambda why: self._over(question, part, why))

    def correct(self, key: int, value: Any, question: Question, part: Part) -> bool:
        found = self.accepted(key, value, question, part)
        return found is not None and found.status == "correct"

    def verdict(self, key: int, value: Any, question: Question, part: Part) -> Verdict:
        slot = (key, question.id, part.name)
        if slot not in self._full:
            self._full[slot] = self.accepted(key, value, question, part) or self.within(
                question.id,
                lambda: self._diagnose(value, question, part),
                lambda why: self._over(question, part, why))
        return self._full[slot]

    def near(self, key: int, value: Any, question: Question, part: Part) -> bool:
        """A cheap variant of the answer: negated, transposed, scaled, or off in a quarter
        of its nonzero entries (what a hand-in guessing at the answer offers)."""
        if self.correct(key, value, question, part):
            return True
        return self.within(question.id, lambda: self._near(value, question, part),
                           lambda why: False)

    def step(self, value: Any, step: Step, question: Question, part: Part) -> StepCheck | None:
        """:func:`check_step` of a student's value (by identity) against ``step``, once."""
        slot = (id(value), question.id, part.name, step.id)
        if slot not in self._steps:
            want = self.expected.step(question.id, part.name, step.key, step.index)
            self._steps[slot] = None if want is None or oversized(value) else \
                self._check_step(value, want, step, question, part)
        return self._steps[slot]

    def foreign(self, value: Any, question: Question, part: Part) -> bool:
        """Whether ``value`` keeps a symbol that no reading maps onto the answer's own (the
        general ``Jbtran(rx, ry, rz, θx, θy, θz)`` a script starts from).  Such a value is
        right only if the symbol cancels, so it is no candidate for an answer by content."""
        own = self.answer_names(question, part) | {n for n, _ in question.specialisations}
        readable = own | {n for ref in own for n in self.assignment.aliases.get(ref, ())}
        got = coerce(part, value)
        return any(s.name not in readable for s in getattr(got, "free_symbols", ()))

    def shape_fits(self, key: int, value: Any, question: Question, part: Part) -> bool:
        """Whether ``value`` is of the kind and the shape ``part`` wants, and small enough to
        judge."""
        slot = (key, question.id, part.name)
        if slot not in self._fits:
            form = (key, part.kind, part.unknown)
            if form not in self._coerced:
                self._coerced[form] = coerce(part, value)
            if key not in self._too_big:
                self._too_big[key] = oversized(value) is not None
            got = self._coerced[form]
            want = self.expected.answer(question.id, part.name)
            self._fits[slot] = got is not None and not self._too_big[key] and (
                kind_of(part).shape(got, want) is None)
        return self._fits[slot]
