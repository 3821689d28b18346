"""Building the student kit's sealed key (:mod:`autograder.judging.key`) from the reference.

Everything the full grader compares a student's value with is hashed here, from the
reference's own values: each part's answer (with the hashes the structural diagnoses look up:
the answer divided by one of its entries, and the answer with one of its symbols in another's
place), its catalogued mistakes, and its intermediate steps, each under every subset of the
question's accepted specialisations.  A key whose points put a reference value near a rounding
edge (or at a pole) is drawn again with a new salt.
"""

from __future__ import annotations

import secrets
from itertools import combinations
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question
from autograder.authoring.catalogue import Catalogue
from autograder.judging.compare import domains_of, names, specialised
from autograder.judging.hashing import Seal, near_rounding_edge
from autograder.judging.key import FORMAT
from autograder.judging.kinds import as_compared, coerce

ATTEMPTS = 20


def build_key(assignment: Assignment, expected: Catalogue) -> dict:
    """The sealed key of ``assignment`` as a JSON document."""
    for _ in range(ATTEMPTS):
        seal = Seal(secrets.token_hex(16), domains_of(assignment.symbols))
        parts = {f"{q.id}/{p.name}": _part(seal, q, p, assignment, expected)
                 for q in assignment.questions for p in q.parts}
        if not any(near_rounding_edge(v) for v in seal.evaluated()):
            return {"format": FORMAT, "assignment": assignment.id, "salt": seal.salt,
                    "symbols": sorted(expected.symbols), "parts": parts,
                    "course_text": sorted(expected.course_text)}
    raise ValueError(f"no salt in {ATTEMPTS} puts every reference value away from a pole "
                     "and a rounding edge")


def _part(seal: Seal, question: Question, part: Part, assignment: Assignment,
          expected: Catalogue) -> dict:
    context = f"{question.id}/{part.name}"
    answer = expected.answer(question.id, part.name)
    sealed: dict[str, Any] = {"kind": part.kind,
                              "failures": expected.failures.get(context, {})}
    catalog = expected.catalog(question.id, part.name)
    kind = part.answer_kind
    if not kind.symbolic:
        got = coerce(part, answer)
        sealed["shape"] = kind.outline(got)
        value = None if part.kit == "hidden" else kind.seal(seal, context, got, part)
        if value is not None:
            sealed["value"] = value
            sealed["catalog"] = [{"codes": list(e.codes),
                                  "value": kind.seal(seal, context, found, part)}
                                 for e in catalog
                                 for found in [kind.coerce(e.value, part)]
                                 if found is not None and kind.shape(got, found) is None]
        return sealed
    rules = question.specialisations
    relations = {r for r in ("scaled", "symbol-swap") if assignment.relation_code(r)}
    defined = {s.key for s in question.chain.steps if s.defines} if question.chain else set()
    sealed.update(
        scalar=not isinstance(answer, sp.MatrixBase), rules=[list(r) for r in rules],
        answer=_matrix(seal, context, as_compared(answer), rules, relations=relations),
        catalog=[{**_matrix(seal, context, as_compared(e.value), rules),
                   "codes": list(e.codes)} for e in catalog],
        steps={key: [_matrix(seal, f"{context}/{key}/{i}",
                             as_compared(expected.step(question.id, part.name, key, i)), rules,
                             defines=key in defined)
                     for i in range(count)]
               for key, count in expected.step_counts(question.id, part.name).items()})
    return sealed


def _matrix(seal: Seal, context: str, value: sp.MatrixBase, rules: tuple[tuple[str, str], ...],
            *, relations: set[str] = frozenset(), defines: bool = False) -> dict:
    """One matrix value sealed under each subset of ``rules``: its entries' hashes and
    float cells, and what ``relations`` look up."""
    variants = {}
    for size in range(len(rules) + 1):
        for applied in combinations(range(len(rules)), size):
            v = specialised(value, rules, applied)
            sealed: dict[str, Any] = {
                "symbols": sorted(names(v)), **_hashes(seal, context, _evaluated(seal, v))}
            if relations:
                sealed["constant"] = [i for i, e in enumerate(v) if not e.free_symbols]
            if "scaled" in relations:
                first = next((i for i, e in enumerate(v) if e != 0), None)
                ratios = None if first is None else seal.ratios(v, first)
                sealed["scaled"] = None if ratios is None else [
                    first, *_hashes(seal, f"scaled:{context}", ratios).values()]
            if "symbol-swap" in relations:
                sealed["swaps"] = {
                    f"{old} {new}": seal.whole(context, v.xreplace(
                        {sp.Symbol(old): sp.Symbol(new)}))
                    for old in sorted(names(v)) for new in sorted(names(v)) if new != old}
            variants[",".join(map(str, applied))] = sealed
    found: dict[str, Any] = {"shape": list(value.shape), "variants": variants}
    if defines and all(e.is_Symbol for e in value):
        found["defines"] = [e.name for e in value]
    return found


def _evaluated(seal: Seal, value: sp.MatrixBase) -> list[list[Any]]:
    return [seal.values(e) for e in value]


def _hashes(seal: Seal, context: str, values: list[list[Any]]) -> dict[str, list]:
    """Each entry's hash of its values at the points, and its float cell at each."""
    return {"entries": [seal.hashed(context, i, found) for i, found in enumerate(values)],
            "near": [[seal.near(context, i, k, v) for k, v in enumerate(found)]
                     for i, found in enumerate(values)]}
