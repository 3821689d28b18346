"""The truth of the student kit: the sealed key (:mod:`autograder.judging.key`).

A student's value is evaluated at the key's points and hashed as the reference's values
were: equal hashes are equal values there, so an entry that agrees at every point is right
(the kit never proves: agreement at the points is its proof).  Structural relations
transform the student's value, never the answer; a scale factor is found by hashing values
divided by one entry's value at the first point, so it is never known.  With floats in a
student's value, an entry within a relative 1e-12 of the sealed one at every point is the
same, found from the float cells the key keeps.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Part, Question, Step
from autograder.judging.compare import POINTS, Comparison, has_float, names
from autograder.judging.hashing import DIGITS, canonical
from autograder.judging.key import Sealed, SealedKey
from autograder.judging.kinds import Outcome

KIT_ONLY = ("this answer is judged when you hand it in: the kit does not carry what judging "
            "it needs")


@dataclass(frozen=True)
class SealedValue:
    """What the key keeps of a value of a kind that is not symbolic (its kind's
    :meth:`~autograder.judging.kinds.base.Kind.seal`), and the codes it stands for."""

    sealed: dict
    context: str
    codes: tuple[str, ...] = ()


class SealedTruth:
    """:class:`autograder.judging.truth.Truth` from a sealed key."""

    reveals = False
    unjudged = KIT_ONLY

    def __init__(self, key: SealedKey) -> None:
        self.key, self.seal = key, key.seal
        self.symbols = key.symbols
        self.course_text = key.course_text

    # ----------------------------------------------------------------- targets

    def stand_in(self, question: Question, part: Part) -> Any:
        return self.key.answer(question.id, part)

    def shown(self, question: Question, part: Part) -> None:
        return None

    def answer(self, question: Question, part: Part) -> Sealed | SealedValue | None:
        if part.answer_kind.symbolic:
            return self.key.target(question.id, part.name)
        raw = self.key.part(question.id, part.name)
        context = f"{question.id}/{part.name}"
        return SealedValue(raw["value"], context) if "value" in raw else None

    def catalog(self, question: Question, part: Part) -> Sequence[Sealed | SealedValue]:
        if part.answer_kind.symbolic:
            return self.key.catalog(question.id, part.name)
        context = f"{question.id}/{part.name}"
        return [SealedValue(e["value"], context, tuple(e["codes"]))
                for e in self.key.part(question.id, part.name).get("catalog", [])]

    def step(self, question: Question, part: Part, step: Step) -> Sealed | None:
        return self.key.step_target(question.id, part.name, step.key, step.index)

    def step_stand_in(self, question: Question, part: Part, step: Step) -> Any:
        return self.key.step(question.id, part.name, step.key, step.index)

    defined = step_stand_in

    def failures(self, question: Question, part: Part) -> Mapping[str, str]:
        return self.key.failures.get(f"{question.id}/{part.name}", {})

    # ----------------------------------------------------------------- comparing by hash

    def names(self, target: Sealed, applied: tuple[int, ...]) -> frozenset[str]:
        return frozenset(target.variant(applied).symbols)

    def agree(self, got: Any, target: Sealed, applied: tuple[int, ...], *,
              prove: bool) -> Comparison:
        """True, False, or None (undecided: no entry differs, some are undefined, as the
        full grader's proof then fails), with the undefined entries."""
        if got.shape != target.shape:
            return Comparison(False)
        variant = target.variant(applied)
        undefined = []
        for i, state in enumerate(self._states(got, target.context, variant.entries,
                                               variant.near)):
            if state == "differs":
                return Comparison(False)
            if state == "undefined":
                undefined.append(divmod(i, got.cols))
        return Comparison(None, (), tuple(undefined)) if undefined else Comparison(True)

    def _matches(self, got: Any, target: Sealed, applied: tuple[int, ...]) -> bool:
        return self.agree(got, target, applied, prove=False).equal is True

    def differing(self, got: Any, target: Sealed, applied: tuple[int, ...]
                  ) -> tuple[tuple[int, int], ...]:
        variant = target.variant(applied)
        return tuple(divmod(i, got.cols) for i, state in enumerate(
            self._states(got, target.context, variant.entries, variant.near))
            if state == "differs")

    def entry(self, target: Sealed, applied: tuple[int, ...], cell: tuple[int, int]) -> None:
        return None

    def scaled(self, got: Any, target: Sealed, applied: tuple[int, ...]
               ) -> tuple[str, ...] | None:
        """``got`` is a constant other than 1 and -1 times the value: its values divided by
        one entry's are the value's divided by the same entry's (the factor stays unknown)."""
        variant = target.variant(applied)
        if variant.scaled is None or got.shape != target.shape:
            return None
        by, hashes, near = variant.scaled
        ratios = self.seal.ratios(got, by)
        if ratios is None or not all(state == "same" for state in self._states(
                got, f"scaled:{target.context}", hashes, near, ratios)):
            return None
        if self._matches(got, target, applied) or self._matches(-got, target, applied):
            return None
        return ()

    def swapped(self, got: Any, target: Sealed, applied: tuple[int, ...], old: str,
                new: str) -> bool:
        """A swap between two of the answer's symbols is looked up; for any other ``new``,
        ``got`` with ``new`` put back as ``old`` must be the answer."""
        variant = target.variant(applied)
        if new in variant.symbols:
            return (variant.swaps or {}).get(f"{old} {new}") == self.seal.whole(
                target.context, got)
        return old not in names(got) and self._matches(
            got.xreplace({sp.Symbol(new): sp.Symbol(old)}), target, applied)

    def constant(self, target: Sealed, applied: tuple[int, ...]) -> frozenset[int]:
        return target.variant(applied).constant

    def nonzero(self, target: Sealed, applied: tuple[int, ...]) -> int:
        variant = target.variant(applied)
        return sum(1 for i, h in enumerate(variant.entries)
                   if h != self.seal.zero(target.context, i))

    def outcome(self, got: Any, target: SealedValue | None, question: Question,
                part: Part, parts: Mapping[str, Any]) -> Outcome | None:
        if target is None:
            return None
        return part.answer_kind.same_sealed(got, target.sealed, self.seal, target.context,
                                            part)

    # ----------------------------------------------------------------- entry states

    def _states(self, got: Any, context: str, hashes: tuple[str, ...], near: tuple,
                values: Any = None) -> Iterator[str]:
        """Per entry, as the full grader's comparison at points decides: "same", "differs",
        or "undefined" (a pole or nan at a point).  With floats in ``got``, an entry within a
        relative 1e-12 of the sealed one at every point (one float cell either way, so up
        to 2e-12) is the same, and an entry that should be 0 must be within 1e-12 of the
        largest.  ``values`` (per entry, per point) are compared instead of ``got``'s own."""
        floats = bool(near) and has_float(got)
        values = values or [self.seal.values(e) for e in got]
        sizes = None
        for i, found in enumerate(values):
            if self.seal.hashed(context, i, found) == hashes[i]:
                yield "same"
                continue
            if any(canonical(v) == "undefined" for v in found):
                yield "undefined"
                continue
            if floats:
                if sizes is None:
                    sizes = [max([abs(n) for n in (sp.N(v[k], DIGITS) for v in values)
                                  if n.is_number] + [sp.Integer(1)]) for k in range(POINTS)]
                if self._within_cells(context, i, found, near[i], sizes):
                    yield "same"
                    continue
            yield "differs"

    def _within_cells(self, context: str, index: int, found: list[Any], cells: tuple,
                      sizes: list[Any]) -> bool:
        for k, value in enumerate(found):
            number = sp.N(value, DIGITS)
            if not number.is_number or not number.is_real:
                return False
            if cells[k] is None:
                if abs(number) > sizes[k] / 10**12:
                    return False
            elif cells[k] not in {self.seal.near(context, index, k, number, d)
                                  for d in (-1, 0, 1)}:
                return False
        return True

