"""The student kit's sealed key: what the kit knows of the answers.

The kit carries no reference answer.  For every value the full grader compares a student's
with -- each answer, each intermediate step, each catalogued mistake -- the key holds salted
hashes of its values at a few points, entry by entry, under every specialisation the question
accepts (``link = 1``), with what the structural diagnoses look up: the answer divided by one
of its entries (so a scale factor is found without being known), and the answer with one of
its symbols in another's place.  A kind that is not symbolic keeps what its own
:meth:`~autograder.judging.kinds.base.Kind.seal` says.  ``graspgrade kit`` writes it
(:mod:`autograder.authoring.keybuilder`); :mod:`autograder.judging.sealed_truth` judges
against it.

The points are no secret (they follow from the key's salt, so a symbol that is no reference
symbol gets a value too), and the key is no stronger than ``check`` itself: it answers "is
this candidate right?" for any candidate and nothing else.  What a candidate may be is not
limited, so a program that tries candidates learns what ``check`` would tell it, faster.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, AssignmentError
from autograder.judging.compare import POINTS, domains_of, rule_value
from autograder.judging.hashing import Seal

FORMAT = 1
PLACEHOLDER = sp.Symbol("sealed")  # a nonzero entry of a stand-in for a sealed value


# --------------------------------------------------------------------------- the key

@dataclass(frozen=True)
class Variant:
    """One sealed value under one set of specialisations."""

    symbols: frozenset[str]
    entries: tuple[str, ...] = ()
    near: tuple[tuple[str | None, ...], ...] = ()  # per entry, per point: its float cell
    constant: frozenset[int] = frozenset()  # entries that depend on no symbol
    scaled: tuple[int, tuple[str, ...], tuple] | None = None  # (divided by, hashes, cells)
    swaps: dict[str, str] | None = None  # "old new" -> whole hash, both the answer's symbols

    @classmethod
    def read(cls, raw: dict) -> "Variant":
        scaled = raw.get("scaled")
        return cls(frozenset(raw["symbols"]), tuple(raw.get("entries", ())),
                   tuple(tuple(cells) for cells in raw.get("near", ())),
                   frozenset(raw.get("constant", ())),
                   (scaled[0], tuple(scaled[1]), tuple(tuple(c) for c in scaled[2]))
                   if scaled else None, raw.get("swaps"))


@dataclass(frozen=True)
class Sealed:
    """A sealed matrix value (an answer, a step, a catalogued mistake) and its variants by
    the specialisations applied (``"0,2"``: the first and the third)."""

    context: str
    shape: tuple[int, int]
    variants: dict[str, Variant]
    codes: tuple[str, ...] = ()  # a catalogued mistake's
    defines: tuple[str, ...] = ()  # a step that names the chain's symbols: those names

    def variant(self, applied: tuple[int, ...]) -> Variant:
        return self.variants[",".join(map(str, applied))]

    @classmethod
    def read(cls, context: str, raw: dict) -> "Sealed":
        return cls(context, tuple(raw["shape"]),
                   {k: Variant.read(v) for k, v in raw["variants"].items()},
                   tuple(raw.get("codes", ())), tuple(raw.get("defines") or ()))


class KeyDamaged(AssignmentError):
    """The kit's key is missing, corrupt or another assignment's (said as an assignment's
    problem is: one line, no traceback)."""


class SealedKey:
    """The kit's sealed key, read from its JSON.  It stands where the full grader's
    :class:`autograder.authoring.catalogue.Catalogue` does: ``answer`` and ``step`` give
    stand-ins that have the value's shape and zero pattern (from the hashes) and nothing
    else."""

    def __init__(self, document: dict, assignment: Assignment | None = None) -> None:
        """The key in ``document``, for ``assignment`` (whose symbols' domains its points
        lie in)."""
        if document.get("format") != FORMAT:
            raise ValueError(f"a sealed key of format {document.get('format')!r}; this kit "
                             f"reads format {FORMAT}")
        self.document = document
        self.seal = Seal(document["salt"], domains_of(assignment.symbols) if assignment else {})
        self.symbols = frozenset(document["symbols"])
        self.course_text = frozenset(document.get("course_text", ()))  # the handout's prose
        self.failures = {k: p.get("failures", {}) for k, p in document["parts"].items()}
        self.warnings: tuple[str, ...] = ()
        self._stand_ins: dict[tuple, Any] = {}
        self._read: dict[tuple, Any] = {}

    @classmethod
    def load(cls, path: Path, assignment: Assignment) -> "SealedKey":
        """The key at ``path``, which must be ``assignment``'s and whole."""
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(document, dict):
                raise ValueError("it is no JSON object")
            key = cls(document, assignment)
            parts = {f"{q.id}/{p.name}" for q in assignment.questions for p in q.parts}
            if key.assignment_id != assignment.id or set(key.document["parts"]) != parts:
                raise ValueError(f"it is not the key of {assignment.id!r} as its toml says")
            key.check(assignment)
        except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as exc:
            raise KeyDamaged(f"the kit's sealed key {path.name} cannot be used ({exc}); "
                             "install the kit again from the file your course gave you") \
                from None
        return key

    def part(self, qid: str, part: str) -> dict:
        return self.document["parts"][f"{qid}/{part}"]

    def check(self, assignment: Assignment) -> None:
        """Raise ValueError unless every sealed value is whole: each variant holds a hash and
        float cells for every entry (a truncated key would fail only midway through)."""
        for question in assignment.questions:
            for part in question.parts:
                raw = self.part(question.id, part.name)
                if "answer" not in raw:
                    continue
                sealed = [self.target(question.id, part.name),
                          *self.catalog(question.id, part.name),
                          *(self.step_target(question.id, part.name, key, i)
                            for key, found in raw.get("steps", {}).items()
                            for i in range(len(found)))]
                subsets = len(raw["rules"])
                for value in sealed:
                    size = value.shape[0] * value.shape[1]
                    if len(value.variants) != 2 ** subsets or any(
                            len(v.entries) != size or len(v.near) != size
                            or any(len(c) != POINTS for c in v.near)
                            for v in value.variants.values()):
                        raise ValueError(f"{value.context} is not whole")

    def _once(self, slot: tuple, read: Any) -> Any:
        if slot not in self._read:
            self._read[slot] = read()
        return self._read[slot]

    def target(self, qid: str, part: str) -> Sealed:
        return self._once(("answer", qid, part), lambda: Sealed.read(
            f"{qid}/{part}", self.part(qid, part)["answer"]))

    def catalog(self, qid: str, part: str) -> list[Sealed]:
        return self._once(("catalog", qid, part), lambda: [
            Sealed.read(f"{qid}/{part}", raw) for raw in self.part(qid, part).get("catalog", [])])

    def step_target(self, qid: str, part: str, key: str, index: int) -> Sealed | None:
        found = self.part(qid, part).get("steps", {}).get(key, [])
        return self._once(("step", qid, part, key, index), lambda: Sealed.read(
            f"{qid}/{part}/{key}/{index}", found[index]) if index < len(found) else None)

    def answer(self, qid: str, part: Any) -> Any:
        """A stand-in of ``part``'s answer: its shape for wording, its zeros for pruning (a
        kind that is not symbolic makes its own, from the outline the key keeps)."""
        raw = self.part(qid, part.name)
        slot = (qid, part.name)
        if slot not in self._stand_ins:
            if "answer" in raw:
                stand_in = self.stand_in(self.target(qid, part.name), tuple(raw["rules"]))
                self._stand_ins[slot] = stand_in[0] if raw["scalar"] else stand_in
            else:
                self._stand_ins[slot] = part.answer_kind.stand_in(raw["shape"])
        return self._stand_ins[slot]

    def step(self, qid: str, part: str, key: str, index: int) -> Any:
        target = self.step_target(qid, part, key, index)
        if target is None:
            return None
        if target.defines:
            return sp.ImmutableMatrix([sp.Symbol(n) for n in target.defines])
        return self.stand_in(target, tuple(self.part(qid, part)["rules"]))

    def stand_in(self, target: Sealed, rules: tuple[tuple[str, str], ...]) -> sp.ImmutableMatrix:
        """A matrix of ``target``'s shape: 0 where it is 0; where it is 0 only once every
        specialisation is applied, a difference that those specialisations make 0; else a
        placeholder symbol."""
        general = target.variant(())
        special = target.variant(tuple(range(len(rules))))
        entries = []
        for i in range(target.shape[0] * target.shape[1]):
            if general.entries[i] == self.seal.zero(target.context, i):
                entries.append(sp.Integer(0))
            elif rules and special.entries[i] == self.seal.zero(target.context, i):
                name, value = rules[0]
                entries.append(sp.Symbol(name) - rule_value(value))
            else:
                entries.append(PLACEHOLDER)
        return sp.ImmutableMatrix(*target.shape, entries)

    @cached_property
    def assignment_id(self) -> str:
        return self.document["assignment"]
