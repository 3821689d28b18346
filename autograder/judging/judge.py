"""The judge: is a student's answer the right one, however it is written, and if not, what
mistake made it?  Written once, over what it may ask of a :class:`~autograder.judging.truth.
Truth` (the reference's values in the full grader, the sealed key in the student kit).

A value is first *screened*: too large to judge safely, or not of the part's kind or shape,
is a verdict of its own.  A symbolic value is then compared with the answer under every
reading of the student's symbols (the assignment's aliases), with the accepted
specialisations (``link = 1``) and with floats read as rationals or within 1e-12; the first
under which it agrees is the verdict, and what was needed is reported.  What neither agrees
nor differs (a proof ran out of time, a pole at a point) goes to a person ("needs-review").

A wrong answer is *diagnosed*, in this order: the catalogued mistakes it equals (the
reference recomputed with each mistake in it), then the structural relations the assignment
declares: negated, transposed, scaled, one symbol in another's place, numbers put in for
symbols.  Its credit is the least partial credit its codes are granted.  A kind that is not
symbolic compares itself (a number within its tolerance, a table cell by cell, a checker)
and is diagnosed by the catalogue and, when it is signed, the negation.

:class:`Judgements` is the table a submission is judged through: each verdict of a candidate
value computed once, and all the work of one question within one time budget.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question, Step
from autograder.budget import Deadline, OverBudget, oversized
from autograder.judging.compare import (
    apply_reading,
    has_float,
    names,
    rationalise,
    reading_note,
    readings,
    rule_notes,
    rule_value,
    specialisation,
    specialised,
)
from autograder.judging.kinds import EntryDiff, Outcome, as_compared, as_matrix, coerce, shape_words
from autograder.judging.truth import Target, Truth

QUESTION_BUDGET_S = 10.0  # everything done with one question's candidates, diagnosis included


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
    special: tuple[int, ...] = ()  # the question's specialisations compared under, by index


@dataclass(frozen=True)
class StepCheck:
    """A student's value of one intermediate step against the reference's."""

    right: bool
    entries: tuple[tuple[int, int], ...] = ()  # 0-based, where it differs
    got: tuple[Any, ...] = ()  # the student's entries there
    expected: tuple[Any, ...] = ()  # the reference's (for staff only; never from the kit)
    notes: tuple[str, ...] = ()  # the reading used: transpose, link = 1, r as w
    shape_problem: str | None = None
    scalar: bool = False  # the step is one number or expression: no entry to point at


class CheckerFailed(ValueError):
    """A kind's comparison (an assignment's checker) raised on a student's value: a person
    decides."""


@dataclass(frozen=True)
class Found:
    """What an equality search found: agreed (True) or undecided (None), under which
    reading, with what notes, the undecided cells, and the specialisations applied."""

    equal: bool | None
    reading: dict[str, str]
    notes: list[str]
    undecided: tuple[tuple[int, int], ...] = ()
    applied: tuple[int, ...] = ()


def places(part: Part, cells: Any) -> str:
    """Where in ``part``'s answer the ``(row, col)`` cells are, as the report says it."""
    named = [part.answer_kind.place(i, j) for i, j in cells]
    return ", ".join(n for n in named if n)


def zeros_missed(got: sp.MatrixBase, want: sp.MatrixBase, question: Question) -> int:
    """How many entries are a literal 0 in ``got`` where ``want`` (specialised as the question
    allows) has none.  No reading of symbols and no specialisation turns such an entry right,
    so this cheap count rules values out before the costly comparisons."""
    rules = {sp.Symbol(n): rule_value(v) for n, v in question.specialisations}
    return sum(1 for g, w in zip(got, want) if g == 0 and w.xreplace(rules) != 0)


def undecided(question: Question, part: Part, cells: Any) -> Verdict:
    """The verdict on a value neither proved equal to the answer nor shown to differ."""
    where = places(part, cells)
    what = f"entries {where} agree" if where else "it agrees"
    return Verdict(question.id, part.name, "needs-review",
                   notes=(f"{what} at random points but could not be proved equal in time; "
                          "a person will check them",))


def _credit(question: Question, codes: list[str]) -> float:
    """The partial credit for a wrong answer named by ``codes``: the least any of them is
    granted.  A relation that only describes what a computed mistake did (the inward normal
    negates K) is left out by the caller."""
    return min((question.partial.get(c, 0.0) for c in codes), default=0.0)


def _moved(reading: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in reading.items() if k != v}


class Judge:
    """Judging against ``truth``, for ``assignment``'s questions (see the module's text)."""

    def __init__(self, assignment: Assignment, truth: Truth) -> None:
        self.assignment, self.truth = assignment, truth

    # ----------------------------------------------------------------- screening

    def screen(self, value: Any, question: Question, part: Part) -> tuple[Verdict | None, Any]:
        """What is decided before any comparison: a value too large to judge, or not of the
        part's kind or shape, is a verdict; any other is returned in the kind's form."""
        kind = part.answer_kind
        value = kind.read(value, part, self.assignment.aliases)
        too_big = oversized(value)
        if too_big:
            return Verdict(question.id, part.name, "needs-review",
                           notes=(f"the answer is too large to judge safely: {too_big}",)), None
        want = self.truth.stand_in(question, part)
        got = coerce(part, value)
        found = shape_words(value) if got is None else kind.shape(got, want)
        if found:
            return Verdict(question.id, part.name, "incorrect",
                           mistakes=self._transposed(got, question, part),
                           shape_problem=f"expected {kind.wanted(want, part)}, found {found}"
                           ), None
        return None, got

    def _transposed(self, got: Any, question: Question, part: Part) -> tuple[str, ...]:
        """The assignment's code for a transposed answer, when a value of the wrong shape is
        the transpose of a right one (``T`` written as a column), else nothing."""
        code = self.assignment.relation_code("transposed")
        if code is None or not isinstance(got, sp.MatrixBase) or got.rows == got.cols:
            return ()
        verdict = self.accept(got.T, question, part)
        return (code,) if verdict is not None and verdict.status == "correct" else ()

    # ----------------------------------------------------------------- specialisations

    def _applied(self, got: sp.MatrixBase, target: Target, question: Question
                 ) -> tuple[int, ...]:
        """Which of the question's specialisations apply to ``got`` against ``target``."""
        rules = question.specialisations
        return specialisation(rules, lambda a: names(specialised(got, rules, a)),
                              lambda a: set(self.truth.names(target, a)))

    def _special(self, got: sp.MatrixBase, target: Target, question: Question
                 ) -> tuple[sp.MatrixBase, tuple[int, ...]]:
        applied = self._applied(got, target, question)
        return specialised(got, question.specialisations, applied), applied

    def equal(self, got: sp.MatrixBase, target: Target, question: Question, *,
              prove: bool = True, literal: bool = False) -> Found | None:
        """The first reading, specialisation and float treatment under which ``got`` agrees
        with ``target`` (or, failing that, is undecided), with the notes that say what was
        used; None when it agrees under none.  ``literal`` reads every symbol as itself."""
        candidates = [(rationalise(got), "floats read as exact rationals (within 1e-12)")]
        if has_float(got):
            candidates.append((got, "floats equal the exact answer within a relative 1e-12"))
        student = names(got)
        known = set(self.truth.symbols) | set(self.truth.names(target, ()))
        options = [{n: n for n in student}] if literal else readings(
            student, known, self.assignment.aliases)
        found = None
        for reading in options:
            for candidate, float_note in candidates:
                g, applied = self._special(apply_reading(candidate, reading), target, question)
                result = self.truth.agree(g, target, applied, prove=prove)
                notes = reading_note(reading) + rule_notes(question.specialisations, applied)
                notes += [float_note] if has_float(got) else []
                if result.equal:
                    return Found(True, reading, notes, applied=applied)
                if result.equal is None and found is None:
                    found = Found(None, reading, notes, result.undecided, applied)
        return found

    def primary(self, got: sp.MatrixBase, target: Target, question: Question
                ) -> tuple[sp.MatrixBase, tuple[int, ...], dict[str, str]]:
        """The reading a wrong value is explained under: the first that lands inside this
        question's symbols, else inside any answer's, else the literal one; with the value
        read so, specialised, and the specialisations applied."""
        student = names(got)
        own = set(self.truth.names(target, ())) | {n for n, _ in question.specialisations}
        options = readings(student, set(self.truth.symbols) | own, self.assignment.aliases)
        best = next((r for r in options if set(r.values()) <= own),
                    next((r for r in options if set(r.values()) <= self.truth.symbols),
                         options[0]))
        g, applied = self._special(apply_reading(rationalise(got), best), target, question)
        return g, applied, best

    # ----------------------------------------------------------------- verdicts

    def accept(self, value: Any, question: Question, part: Part, *,
               literal: bool = False, parts: Mapping[str, Any] | None = None
               ) -> Verdict | None:
        """The verdict on ``value`` when it needs no diagnosis: correct, undecided, or of the
        wrong shape or kind.  None means it is a wrong answer of the right shape (see
        :meth:`diagnose`).  ``parts``: the values bound to the question's other parts, for
        a kind whose comparison sees them."""
        refused, got = self.screen(value, question, part)
        if refused:
            return refused
        if not part.answer_kind.symbolic:
            return self.by_kind(got, question, part, parts)
        got = as_compared(got)
        if zeros_missed(got, as_compared(self.truth.stand_in(question, part)), question):
            return None  # a 0 where the answer has none: no reading makes it right
        found = self.equal(got, self.truth.answer(question, part), question, literal=literal)
        if found is None:
            return None
        if found.equal is None:
            return undecided(question, part, found.undecided)
        return Verdict(question.id, part.name, "correct", 1.0, notes=tuple(found.notes),
                       reading=_moved(found.reading), special=found.applied)

    def diagnose(self, value: Any, question: Question, part: Part) -> Verdict:
        """Name what a wrong answer of a symbolic kind came from: the catalogued mistakes
        that reproduce it, else the structural relations it stands in."""
        target = self.truth.answer(question, part)
        g, applied, reading = self.primary(as_compared(coerce(part, value)), target, question)
        codes: list[str] = []
        details: list[str] = []
        revealing: tuple[str, ...] = ()

        def add(*found: str) -> None:
            codes.extend(c for c in found if c not in codes)

        for entry in self.truth.catalog(question, part):
            if self.truth.agree(g, entry, self._applied(g, entry, question),
                                prove=False).equal is True:
                add(*entry.codes)
        computed = list(codes)  # what the reference, recomputed with a mistake, explains
        code = self.assignment.relation_code

        def agrees(form: sp.MatrixBase) -> bool:
            return self.truth.agree(form, target, applied, prove=False).equal is True

        # a value a catalogued mistake reproduces is not also "negated" or "scaled": the
        # relations would only say it again, less specifically
        if code("negated") and not computed and agrees(-g):
            add(code("negated"))
        if code("transposed") and not computed and agrees(g.T):
            add(code("transposed"))
        if code("scaled") and not computed:
            factor = self.truth.scaled(g, target, applied)
            if factor is not None:
                add(code("scaled"))
                revealing = factor
        swapped = code("symbol-swap")
        if swapped and (not codes or swapped in codes):
            swap = self._substitution(g, target, applied)
            if swap:
                add(swapped)
                details.append(f"{swap[1]} stands where {swap[0]} belongs")
        missing = sorted(self.truth.names(target, applied) - names(g))
        constant = self.truth.constant(target, applied)
        numbers = any(x.is_number and x != 0 and i not in constant for i, x in enumerate(g))
        if code("numbers-for-symbols") and not codes and missing and numbers:
            add(code("numbers-for-symbols"))
            details.append("missing symbols: " + ", ".join(missing))
        notes = reading_note(reading) + rule_notes(question.specialisations, applied)
        return Verdict(question.id, part.name, "incorrect", _credit(question, computed or codes),
                       tuple(codes), tuple(details), revealing, tuple(notes), _moved(reading),
                       self._diff(g, target, applied, part), special=applied)

    def _substitution(self, got: sp.MatrixBase, target: Target,
                      applied: tuple[int, ...]) -> tuple[str, str] | None:
        """The first symbol ``old`` of the answer that ``got`` has ``new`` in place of."""
        pool = sorted({*self.truth.symbols, *names(got)})
        for old in sorted(self.truth.names(target, applied)):
            for new in pool:
                if new != old and self.truth.swapped(got, target, applied, old, new):
                    return old, new
        return None

    def _diff(self, got: sp.MatrixBase, target: Target, applied: tuple[int, ...],
              part: Part) -> tuple[EntryDiff, ...]:
        """The entries where ``got`` differs from ``target`` at the points."""
        place = part.answer_kind.place
        return tuple(EntryDiff(i, j, got[i, j], self.truth.entry(target, applied, (i, j))
                               if self.truth.reveals else None, place(i, j))
                     for i, j in self.truth.differing(got, target, applied))

    def by_kind(self, got: Any, question: Question, part: Part,
                parts: Mapping[str, Any] | None = None) -> Verdict:
        """A kind that is not compared symbolically: its own comparison decides (told the
        values bound to the question's other ``parts``), and a wrong answer is named by the
        catalogued mistakes (and, for a signed kind, the negation) it equals."""
        parts = parts or {}
        target = self.truth.answer(question, part)
        outcome = self._outcome(got, target, question, part, parts)
        if outcome is None:
            return Verdict(question.id, part.name, "needs-review", notes=(self.truth.unjudged,))
        if outcome.correct is None:
            return Verdict(question.id, part.name, "needs-review", details=outcome.details,
                           revealing=outcome.staff, notes=outcome.notes)
        if outcome.correct:
            return Verdict(question.id, part.name, "correct", 1.0, details=outcome.details,
                           notes=outcome.notes)
        codes: list[str] = []
        for entry in self.truth.catalog(question, part):
            found = self._outcome(got, entry, question, part, parts)
            if found is not None and found.correct:
                codes.extend(c for c in entry.codes if c not in codes)
        computed = list(codes)
        negated = self.assignment.relation_code("negated")
        if negated and part.answer_kind.signed:
            found = self._outcome(-got, target, question, part, parts)
            if found is not None and found.correct:
                codes.append(negated)
        place = part.answer_kind.place
        diff = tuple(replace(d, place=place(d.row, d.col)) for d in outcome.diff)
        return Verdict(question.id, part.name, "incorrect", _credit(question, computed or codes),
                       tuple(codes), outcome.details, notes=outcome.notes, diff=diff)

    def _outcome(self, got: Any, target: Target, question: Question, part: Part,
                 parts: Mapping[str, Any]) -> Outcome | None:
        """The kind's comparison; one that fails (an instructor's checker) is said so."""
        try:
            return self.truth.outcome(got, target, question, part, parts)
        except OverBudget:
            raise
        except Exception as exc:  # the instructor's checker: say how it failed
            raise CheckerFailed(f"the assignment's checker failed on this value "
                                f"({type(exc).__name__}: {str(exc)[:200]})") from None

    def judge(self, value: Any, question: Question, part: Part) -> Verdict:
        """Judge one bound value against ``part``'s answer."""
        return self.accept(value, question, part) or self.diagnose(value, question, part)

    def differences(self, value: Any, question: Question, part: Part
                    ) -> tuple[EntryDiff, ...]:
        """Where a value of the part's kind differs from the answer, read as it is."""
        return self._diff(as_compared(coerce(part, value)), self.truth.answer(question, part),
                          (), part)

    # ----------------------------------------------------------------- near variants

    def near(self, value: Any, question: Question, part: Part) -> bool:
        """Whether a wrong value of the answer's shape is a cheap variant of it: negated,
        transposed, scaled, or off in a quarter of its nonzero entries (at least one)."""
        target = self.truth.answer(question, part)
        got, applied = self._special(rationalise(as_compared(coerce(part, value))), target,
                                     question)
        if any(self.truth.agree(form, target, applied, prove=False).equal is True
               for form in (-got, got.T)):
            return True
        if self.truth.scaled(got, target, applied) is not None:
            return True
        few = max(1, self.truth.nonzero(target, applied) // 4)
        return len(self.truth.differing(got, target, applied)) <= few

    # ----------------------------------------------------------------- steps

    def check_step(self, value: Any, step: Step, question: Question, part: Part
                   ) -> StepCheck | None:
        """A student's value of an intermediate step against the reference's; None if it is
        not a matrix (or one expression) or the reference has no such step.  Agreement at the points is taken as
        equality (a step is evidence, not a grade); with ``step.transpose`` the transposed
        value is an accepted way of writing it."""
        got = as_matrix(value)
        if got is None and isinstance(value, sp.Expr):
            got = sp.ImmutableMatrix([[value]])  # a step that is one expression (‖c_u‖)
        target = self.truth.step(question, part, step)
        if got is None or target is None:
            return None
        shape = self.truth.step_stand_in(question, part, step)
        shape = as_compared(shape).shape
        forms = [(got, [])] + ([(got.T, ["read as its transpose"])] if step.transpose else [])
        same = [(form, note) for form, note in forms if form.shape == shape]
        for form, note in same:
            found = self.equal(form, target, question, prove=False)
            if found is not None and found.equal:
                return StepCheck(True, notes=tuple(note + found.notes))
        if not same:
            return StepCheck(False, shape_problem=f"is {shape_words(got)}, where "
                                                  f"a {shape[0]}x{shape[1]} matrix belongs")
        form, note = same[0]
        g, applied, reading = self.primary(form, target, question)
        cells = self.truth.differing(g, target, applied)
        expected = tuple(self.truth.entry(target, applied, c) for c in cells) \
            if self.truth.reveals else ()
        return StepCheck(False, cells, tuple(g[c] for c in cells), expected,
                         tuple(note + reading_note(reading)), scalar=shape == (1, 1))


def _identities(parts: Mapping[str, Any] | None) -> tuple:
    """The values ``parts`` holds, by identity: what a verdict given them is remembered by."""
    return tuple(sorted((name, id(value)) for name, value in (parts or {}).items()))


class Judgements:
    """The table a submission is judged through: the verdicts of its candidate values
    against the question parts they could answer, each computed once (binding reads it to
    choose, scoring reuses it), and everything done for one question within one time
    budget (:meth:`within`): past it, the verdict is needs-review.

    Candidates are keyed by their index in the capture.  ``accepted`` is the cheap half (is
    it right?); ``verdict`` adds the diagnosis of a wrong answer.
    """

    def __init__(self, assignment: Assignment, truth: Truth,
                 budget_s: float = QUESTION_BUDGET_S) -> None:
        self.assignment, self.truth = assignment, truth
        self.judge = Judge(assignment, truth)
        self.budget_s = budget_s
        self._accepted: dict[tuple, Verdict | None] = {}
        self._full: dict[tuple, Verdict] = {}
        self._spent: dict[str, float] = {}
        self._fits: dict[tuple[int, str, str], bool] = {}
        self._coerced: dict[tuple[int, str, str], Any] = {}
        self._too_big: dict[int, bool] = {}
        self._steps: dict[tuple[int, str, str, str], StepCheck | None] = {}

    def within(self, qid: str, work: Callable[[], Any], fallback: Callable[[str], Any]) -> Any:
        """``work()`` under what is left of question ``qid``'s budget; else ``fallback(why)``.

        A student's expression that sympy cannot work on (it raises) costs only this
        question, in the same way."""
        left = self.budget_s - self._spent.get(qid, 0.0)
        if left <= 0:
            return fallback(self._late)
        deadline, started = Deadline(left), time.process_time()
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
            self._spent[qid] = self._spent.get(qid, 0.0) + time.process_time() - started

    @property
    def _late(self) -> str:
        return (f"judging it took more than the {self.budget_s:g} s of computing this question "
                "may take")

    def _over(self, question: Question, part: Part, why: str) -> Verdict:
        return Verdict(question.id, part.name, "needs-review",
                       notes=(f"{why}; a person will check it",))

    def _judged(self, question: Question, part: Part, work: Callable[[], Any]) -> Any:
        return self.within(question.id, work, lambda why: self._over(question, part, why))

    def accepted(self, key: int, value: Any, question: Question, part: Part,
                 parts: Mapping[str, Any] | None = None) -> Verdict | None:
        """The cheap half of the verdict (see :meth:`Judge.accept`); ``parts``, the question's
        other parts' values (by name), for a kind whose comparison sees them."""
        slot = (key, question.id, part.name, _identities(parts))
        if slot not in self._accepted:
            self._accepted[slot] = self._judged(
                question, part, lambda: self.judge.accept(value, question, part, parts=parts))
        return self._accepted[slot]

    def correct(self, key: int, value: Any, question: Question, part: Part) -> bool:
        found = self.accepted(key, value, question, part)
        return found is not None and found.status == "correct"

    def verdict(self, key: int, value: Any, question: Question, part: Part,
                parts: Mapping[str, Any] | None = None) -> Verdict:
        slot = (key, question.id, part.name, _identities(parts))
        if slot not in self._full:
            self._full[slot] = self.accepted(key, value, question, part, parts) or \
                self._judged(question, part, lambda: self.judge.diagnose(value, question, part))
        return self._full[slot]

    def literally(self, value: Any, question: Question, part: Part) -> Verdict:
        """The verdict with every symbol read as itself, when the hand-in gives no ground for
        reading a scalar answer's symbols otherwise."""
        def literal() -> Verdict:
            found = self.judge.accept(value, question, part, literal=True)
            if found is not None:
                return found
            return Verdict(question.id, part.name, "incorrect",
                           diff=self.judge.differences(value, question, part))

        return self._judged(question, part, literal)

    def near(self, key: int, value: Any, question: Question, part: Part) -> bool:
        """A cheap variant of the answer: negated, transposed, scaled, or off in a quarter
        of its nonzero entries (what a hand-in guessing at the answer offers); of a kind that
        is not symbolic, a known mistake of it (two unrelated numbers are no variants of
        each other)."""
        if self.correct(key, value, question, part):
            return True
        if not part.answer_kind.symbolic:
            return bool(self.verdict(key, value, question, part).mistakes)
        return self.within(question.id, lambda: self.judge.near(value, question, part),
                           lambda why: False)

    def step(self, value: Any, step: Step, question: Question, part: Part) -> StepCheck | None:
        """:meth:`Judge.check_step` of a student's value (by identity) against ``step``,
        once."""
        slot = (id(value), question.id, part.name, step.id)
        if slot not in self._steps:
            self._steps[slot] = None if oversized(value) else self.judge.check_step(
                value, step, question, part)
        return self._steps[slot]

    def answer_names(self, question: Question, part: Part) -> set[str]:
        """The names of the symbols in ``part``'s answer."""
        target = self.truth.answer(question, part)
        return set(self.truth.names(target, ())) if part.answer_kind.symbolic else set()

    def foreign(self, value: Any, question: Question, part: Part) -> bool:
        """Whether ``value`` keeps a symbol that no reading maps onto the answer's own (the
        general ``Jbtran(rx, ry, rz, θx, θy, θz)`` a script starts from).  Such a value is
        right only if the symbol cancels, so it is no candidate for an answer by content."""
        own = self.answer_names(question, part) | {n for n, _ in question.specialisations}
        readable = own | {n for ref in own for n in self.assignment.aliases.get(ref, ())}
        got = coerce(part, value)
        return any(s.name not in readable for s in getattr(got, "free_symbols", ()))

    def coerced(self, key: int, value: Any, part: Part) -> Any:
        """``value`` (candidate ``key``) in the form ``part``'s kind reads, once."""
        form = (key, part.kind, repr(sorted(part.options.items())))
        if form not in self._coerced:
            self._coerced[form] = coerce(part, value)
        return self._coerced[form]

    def shape_fits(self, key: int, value: Any, question: Question, part: Part) -> bool:
        """Whether ``value`` is of the kind and the shape ``part`` wants, and small enough to
        judge."""
        slot = (key, question.id, part.name)
        if slot not in self._fits:
            if key not in self._too_big:
                self._too_big[key] = oversized(value) is not None
            got = self.coerced(key, value, part)
            want = self.truth.stand_in(question, part)
            self._fits[slot] = got is not None and not self._too_big[key] and (
                part.answer_kind.shape(got, want) is None)
        return self._fits[slot]
