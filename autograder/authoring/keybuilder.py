"""Sealing an assignment's answers into the student kit's key (see :mod:`autograder.judging.key`).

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
from autograder.authoring.catalogue import Expected
from autograder.judging.judge import POINTS, names, specialised
from autograder.judging.kinds import as_compared, coerce, kind_of
from autograder.judging.key import (FINE, FORMAT, WORKING, Seal, canonical, grid_position,
                               near_rounding_edge)

ATTEMPTS = 20


def build_key(assignment: Assignment, expected: Expected) -> dict:
    """The sealed key of ``assignment`` as a JSON document."""
    for _ in range(ATTEMPTS):
        seal = Seal(secrets.token_hex(16))
        parts = {f"{q.id}/{p.name}": _part(seal, q, p, assignment, expected)
                 for q in assignment.questions for p in q.parts}
        if not any(near_rounding_edge(v) for v in seal.evaluated()):
            return {"format": FORMAT, "assignment": assignment.id, "salt": seal.salt,
                    "symbols": sorted(expected.symbols), "parts": parts}
    raise ValueError(f"no salt in {ATTEMPTS} puts every reference value away from a pole "
                     "and a rounding edge")


def _part(seal: Seal, question: Question, part: Part, assignment: Assignment,
          expected: Expected) -> dict:
    context = f"{question.id}/{part.name}"
    answer = expected.answer(question.id, part.name)
    sealed: dict[str, Any] = {"kind": part.kind,
                              "failures": expected.failures.get(context, {})}
    catalog = expected.catalog(question.id, part.name)
    if not kind_of(part).symbolic:
        got = coerce(part, answer)
        sealed["shape"] = _shape(got)
        if not part.checker:
            sealed["value"] = _kind_value(seal, context, got, part)
            sealed["catalog"] = [{"codes": list(e.codes),
                                  "value": _kind_value(seal, context, value, part)}
                                 for e in catalog
                                 for value in [kind_of(part).coerce(e.value, part)]
                                 if value is not None and _shape(value) == _shape(got)]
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


def _shape(value: Any) -> tuple[int, int] | None:
    """A table's or a matrix's shape; None for a single value."""
    if isinstance(value, sp.MatrixBase):
        return value.shape
    return (len(value), len(value[0])) if isinstance(value, (list, tuple)) else None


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


def _kind_value(seal: Seal, context: str, value: Any, part: Part) -> dict:
    """A number, an integer or a table sealed as the kit compares it."""
    if part.kind == "integer":
        return {"exact": seal.digest("integer", context, int(value))}
    if part.kind == "table":
        rows = value.tolist() if isinstance(value, sp.MatrixBase) else [list(r) for r in value]
        return {"cell": [[seal.digest("cell", context, i, j, sp.sympify(c))
                          for j, c in enumerate(row)] for i, row in enumerate(rows)],
                "feasible": [[seal.digest("feasible", context, i, j,
                                          sp.true if c >= 0 else sp.false)
                              for j, c in enumerate(row)] for i, row in enumerate(rows)]}
    return _number(seal, context, sp.N(value, WORKING), part.tolerance)


def _number(seal: Seal, context: str, want: sp.Float, tolerance: float) -> dict:
    """A number's exact hash and, for a tolerance, its grid: the coarse cells wholly within
    it, and the fine cells of the two edge cells whose middle is."""
    sealed: dict[str, Any] = {"exact": seal.digest("number", context, canonical(want)),
                              "zero": None, "coarse": [], "fine": []}
    if want == 0:
        sealed["zero"] = seal.digest("zero", context)
        return sealed
    if not tolerance:
        return sealed
    sign = "+" if want > 0 else "-"
    size, band = abs(want), sp.Rational(str(tolerance))
    low, high = grid_position(size * (1 - band), tolerance), grid_position(size * (1 + band),
                                                                          tolerance)
    first, last = int(sp.floor(low)), int(sp.floor(high))
    sealed["coarse"] = [seal.digest("coarse", context, sign, k) for k in range(first + 1, last)]
    sealed["fine"] = [seal.digest("fine", context, sign, m)
                      for k in {first, last} for m in range(k * FINE, (k + 1) * FINE)
                      if low <= sp.Rational(2 * m + 1, 2 * FINE) <= high]
    return sealed
