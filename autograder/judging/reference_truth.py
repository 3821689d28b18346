"""The truth of the full grader: the reference's own values (:class:`autograder.authoring.
catalogue.Catalogue`), compared exactly at random points and proved where they agree."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question, Step
from autograder.authoring.catalogue import Catalogue
from autograder.judging.compare import (
    Comparison,
    compare,
    constant_factor,
    domains_of,
    matches,
    names,
    specialised,
)
from autograder.judging.kinds import Context, Outcome, as_compared, coerce


@dataclass(eq=False)
class Known:
    """A reference value to compare with: the compared matrix of a symbolic kind (or a
    non-symbolic kind's value), the question's specialisations, and the mistake codes it
    stands for; its specialised forms are made once."""

    value: Any
    rules: tuple[tuple[str, str], ...]
    codes: tuple[str, ...] = ()
    _at: dict[tuple[int, ...], Any] = field(default_factory=dict)

    def at(self, applied: tuple[int, ...]) -> Any:
        if applied not in self._at:
            self._at[applied] = specialised(self.value, self.rules, applied)
        return self._at[applied]


class ReferenceTruth:
    """:class:`autograder.judging.truth.Truth` from the reference's values."""

    reveals = True
    unjudged = ""

    def __init__(self, assignment: Assignment, catalogue: Catalogue) -> None:
        self.assignment, self.catalogue = assignment, catalogue
        catalogue.load_functions()
        self.symbols = catalogue.symbols
        self.course_text = catalogue.course_text
        self.domains = domains_of(assignment.symbols)
        self._known: dict[tuple, Any] = {}

    def _once(self, slot: tuple, make: Any) -> Any:
        if slot not in self._known:
            self._known[slot] = make()
        return self._known[slot]

    def stand_in(self, question: Question, part: Part) -> Any:
        return self.catalogue.answer(question.id, part.name)

    shown = stand_in

    def answer(self, question: Question, part: Part) -> Known:
        def make() -> Known:
            value = self.catalogue.answer(question.id, part.name)
            return Known(as_compared(value) if part.answer_kind.symbolic else value,
                         question.specialisations)

        return self._once(("answer", question.id, part.name), make)

    def catalog(self, question: Question, part: Part) -> Sequence[Known]:
        def make() -> list[Known]:
            entries = self.catalogue.catalog(question.id, part.name)
            rules = question.specialisations
            if part.answer_kind.symbolic:
                return [Known(as_compared(e.value), rules, e.codes) for e in entries]
            answer = coerce(part, self.catalogue.answer(question.id, part.name))
            found = []
            for entry in entries:  # of the answer's kind and shape
                value = part.answer_kind.coerce(entry.value, part)
                if value is not None and part.answer_kind.shape(answer, value) is None:
                    found.append(Known(value, rules, entry.codes))
            return found

        return self._once(("catalog", question.id, part.name), make)

    def step(self, question: Question, part: Part, step: Step) -> Known | None:
        def make() -> Known | None:
            value = self.step_stand_in(question, part, step)
            return None if value is None else Known(as_compared(value),
                                                    question.specialisations)

        return self._once(("step", question.id, part.name, step.key, step.index), make)

    def step_stand_in(self, question: Question, part: Part, step: Step) -> Any:
        return self.catalogue.step(question.id, part.name, step.key, step.index)

    defined = step_stand_in

    def failures(self, question: Question, part: Part) -> Mapping[str, str]:
        return self.catalogue.failures.get(f"{question.id}/{part.name}", {})

    def names(self, target: Known, applied: tuple[int, ...]) -> frozenset[str]:
        return frozenset(names(target.at(applied)))

    def agree(self, got: Any, target: Known, applied: tuple[int, ...], *,
              prove: bool) -> Comparison:
        want = target.at(applied)
        if got.shape != want.shape:
            return Comparison(False)
        return compare(got, want, prove=prove, domains=self.domains, first_difference=True)

    def differing(self, got: Any, target: Known, applied: tuple[int, ...]
                  ) -> tuple[tuple[int, int], ...]:
        return compare(got, target.at(applied), prove=False, domains=self.domains).differing

    def entry(self, target: Known, applied: tuple[int, ...], cell: tuple[int, int]) -> Any:
        return target.at(applied)[cell]

    def scaled(self, got: Any, target: Known, applied: tuple[int, ...]
               ) -> tuple[str, ...] | None:
        factor = constant_factor(got, target.at(applied), self.domains)
        return None if factor is None else (f"the factor is {factor}",)

    def swapped(self, got: Any, target: Known, applied: tuple[int, ...], old: str,
                new: str) -> bool:
        return matches(got, target.at(applied).xreplace({sp.Symbol(old): sp.Symbol(new)}),
                       domains=self.domains)

    def constant(self, target: Known, applied: tuple[int, ...]) -> frozenset[int]:
        return frozenset(i for i, e in enumerate(target.at(applied)) if not e.free_symbols)

    def nonzero(self, target: Known, applied: tuple[int, ...]) -> int:
        return sum(1 for e in target.at(applied) if e != 0)

    def outcome(self, got: Any, target: Known, question: Question, part: Part,
                parts: Mapping[str, Any]) -> Outcome:
        context = Context(lambda key: self.catalogue.function(question.id, part.name, key),
                          parts, self.domains)
        return part.answer_kind.same(got, target.value, part, context)
