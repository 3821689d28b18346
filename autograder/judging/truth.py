"""What the judge may ask of the truth, and the two that answer it.

The judge (:mod:`autograder.judging.judge`) never holds an expected value.  It asks a
:class:`Truth` about *targets*: the answer of a question part, each catalogued mistake of it,
each intermediate step of its chain.  Of a symbolic target, under a set of the question's
specialisations (``applied``): which symbols it has, whether a student's matrix agrees with
it (proved, or at points), where they differ, whether the matrix is a constant multiple of it
or it with one symbol in another's place, which entries are constants, how many are nonzero.
Of any other kind's target: the kind's own comparison.

Two truths answer: :class:`autograder.judging.reference_truth.ReferenceTruth`, from the
reference's own values (the full grader), and :class:`autograder.judging.sealed_truth.
SealedTruth`, from the student kit's sealed key (hashes of those values at a few points).
Everything else about judging -- screening, readings, the order of the diagnoses, credit --
is written once, in the judge, for both.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from autograder.authoring.assignment import Part, Question, Step
from autograder.judging.compare import Comparison
from autograder.judging.kinds import Outcome


class Target(Protocol):
    """A value the judge compares with (opaque but for the mistake codes it stands for)."""

    codes: tuple[str, ...]


Cell = tuple[int, int]


class Truth(Protocol):
    symbols: frozenset[str]  # every symbol of the reference's answers
    reveals: bool  # whether it can say what an expected entry is (the kit cannot)
    unjudged: str  # why an answer it cannot judge (:meth:`outcome` is None) waits
    course_text: frozenset[str]  # the handout's own prose, in normal form: not an answer

    def stand_in(self, question: Question, part: Part) -> Any:
        """A value with the answer's shape and zeros (for wording and for pruning)."""

    def shown(self, question: Question, part: Part) -> Any:
        """The answer, for a revealed report; None where it is never shown."""

    def answer(self, question: Question, part: Part) -> Target | None:
        """The part's answer (None: nothing to compare with, as for a checked part in the
        kit)."""

    def catalog(self, question: Question, part: Part) -> Sequence[Target]:
        """The part's catalogued mistakes, each a target with its codes."""

    def step(self, question: Question, part: Part, step: Step) -> Target | None:
        """The reference's value of an intermediate step (None: it has none)."""

    def step_stand_in(self, question: Question, part: Part, step: Step) -> Any:
        """A step's shape and zeros, as :meth:`stand_in` (None: no such step)."""

    def defined(self, question: Question, part: Part, step: Step) -> Any:
        """The symbols a step that ``defines`` the chain's variables lists, as a matrix."""

    def failures(self, question: Question, part: Part) -> Mapping[str, str]:
        """The mistake codes whose reference computation fails, with why."""

    def names(self, target: Target, applied: tuple[int, ...]) -> frozenset[str]:
        """The symbols of ``target`` with the specialisations ``applied``."""

    def agree(self, got: Any, target: Target, applied: tuple[int, ...], *,
              prove: bool) -> Comparison:
        """Whether ``got`` is ``target`` (False for another shape); ``prove`` asks for a
        proof where the points agree, else agreement at the points is enough."""

    def differing(self, got: Any, target: Target, applied: tuple[int, ...]) -> tuple[Cell, ...]:
        """Where ``got`` (of ``target``'s shape) differs from it at the points."""

    def entry(self, target: Target, applied: tuple[int, ...], cell: Cell) -> Any:
        """``target``'s entry at ``cell`` (only asked when it :attr:`reveals`)."""

    def scaled(self, got: Any, target: Target, applied: tuple[int, ...]
               ) -> tuple[str, ...] | None:
        """None unless ``got`` is a constant other than 1 and -1 times ``target``; else what
        reveals the factor (for staff only; nothing where the factor is never known)."""

    def swapped(self, got: Any, target: Target, applied: tuple[int, ...], old: str,
                new: str) -> bool:
        """Whether ``got`` is ``target`` with the symbol ``new`` in ``old``'s place."""

    def constant(self, target: Target, applied: tuple[int, ...]) -> frozenset[int]:
        """The entries of ``target`` that depend on no symbol."""

    def nonzero(self, target: Target, applied: tuple[int, ...]) -> int:
        """How many entries of ``target`` are not 0."""

    def outcome(self, got: Any, target: Target, question: Question, part: Part,
                parts: Mapping[str, Any]) -> Outcome | None:
        """The comparison of a kind that is not symbolic, told the values bound to the
        question's other ``parts`` (None: this truth cannot judge it, see
        :attr:`unjudged`)."""
