"""A student's values against a question's chain of intermediate steps, by the names
students give them: what binding asks (how far does a file follow a question's computation?)
and what tracing starts from (:mod:`autograder.grading.trace`).

A step that ``defines`` the chain's variables (the body twist ``Matrix([u1, ..., u6])``) maps
the student's names for them onto the reference's, position by position, whatever they are
called; every other step is checked by :meth:`autograder.judging.judge.Judgements.step`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import sympy as sp

from autograder.authoring.assignment import Part, Question, Step
from autograder.judging.judge import Judgements, StepCheck
from autograder.judging.kinds import as_matrix
from autograder.sandbox import Value


@dataclass(frozen=True)
class StepFinding:
    """A student's value of one step, and how it compares with the reference's."""

    step: Step
    value: Value
    check: StepCheck
    how: str  # "name" | "value"


def read_variables(question: Question, part: Part, pool: list[Value],
                    table: Judgements) -> list[Value]:
    """The pool with the student's names for the chain's variables replaced by the
    reference's: a step that ``defines`` them (the body twist ``Matrix([u1, ..., u6])``) maps
    them position by position, whatever they are called."""
    for step in question.chain.steps if question.chain else ():
        want = table.truth.defined(question, part, step) if step.defines else None
        if want is None:
            continue
        value = next((v for v in pool for n in step.names if v.name == n), None)
        got = as_matrix(value.value) if value is not None else None
        if (got is None or len(got) != len(want) or not all(e.is_Symbol for e in got)
                or len(set(got)) != len(got)):
            continue
        swap = {g: w for g, w in zip(got, want) if g != w}
        return [dataclasses.replace(v, value=v.value.xreplace(swap))
                if swap and isinstance(v.value, (sp.Basic, sp.MatrixBase)) else v for v in pool]
    return pool


def agreement(question: Question, part: Part, file: str, values: list[Value],
              table: Judgements) -> int:
    """How many of ``question``'s steps ``file`` computes right, by their names: which
    question's computation a file follows, when its answer is right for none."""
    pool = read_variables(question, part, [v for v in values if v.file == file], table)
    return sum(f.check.right for f in by_name(question, part, pool, set(), table).values())


def by_name(question: Question, part: Part, pool: list[Value], taken: set[tuple[str, str]],
             table: Judgements) -> dict[str, StepFinding]:
    """The steps of ``question``'s chain found under their names in ``pool``."""
    found: dict[str, StepFinding] = {}
    for step in question.chain.steps if question.chain else ():
        for name in step.names:
            value = next((v for v in pool if v.name == name), None)
            result = table.step(value.value, step, question, part) if value else None
            if result is None:
                continue
            if step.id not in found or found[step.id].check.shape_problem:
                found[step.id] = StepFinding(step, value, result, "name")
            if not result.shape_problem:
                break  # else another of its names may hold it: Q1's H beside Q2's H_soft
    for finding in found.values():
        taken.add((finding.value.file, finding.value.name))
    return found
