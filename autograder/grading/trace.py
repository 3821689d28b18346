"""Stage 4 of grading, trace: where a wrong answer's computation first went wrong.

An assignment may declare, per question, the chain of intermediate steps its reference
computes (the finger's Jacobian, the contact map, ... the finger's term), with the names
students give them.  For a wrong answer the student's own intermediates are found — by name,
else by value (a value of the step's shape equal to the reference's, or a few entries off) —
and compared in the chain's order; the first that differs is reported with its entries.  When
every step found is right, the break lies between the last of them and the answer.  For a
right answer a wrong step is reported too, as harmless: it does not change the answer.
"""

from __future__ import annotations

from dataclasses import dataclass

from autograder.authoring.assignment import Assignment, Part, Question, Step, file_questions
from autograder.grading.bind import Answers
from autograder.grading.verdicts import Judged
from autograder.judging.chain import StepFinding, by_name, read_variables
from autograder.judging.compare import few_entries
from autograder.judging.judge import Judgements, StepCheck, Verdict, zeros_missed
from autograder.judging.kinds import as_matrix
from autograder.sandbox import Value


@dataclass(frozen=True)
class Trace:
    """What the step search concluded; every field empty when it found nothing to say."""

    first_wrong: StepFinding | None = None  # a wrong answer's first wrong step
    chain_break: str | None = None  # every step found is right: where the chain breaks
    harmless: tuple[StepFinding, ...] = ()  # a right answer's wrong steps
    cut: str | None = None  # why the search stopped before it was done


def _candidates(question: Question, answer: Value, values: list[Value],
                assignment: Assignment) -> list[Value]:
    """The values the answer's computation may have left: its own file first (in a notebook,
    what stood before the answer's cell: the latest value of each name up to it), then
    files that point at no other question (a helper computing the Jacobians for all): a file
    meant for another question computes that question's steps, not this one's."""
    own, other = [], []
    for value in values:
        if value.file == answer.file:
            if answer.cell is None or (value.cell or 0) <= answer.cell:
                own.append(value)
        else:
            meant = file_questions(value.file, assignment)
            if not meant or question.id in meant:
                other.append(value)
    latest: dict[tuple[str, str], Value] = {}
    for value in own + other:
        latest[(value.file, value.name)] = value
    ordered = [v for v in own if latest[(v.file, v.name)] is v]
    return ordered + [v for v in other if latest[(v.file, v.name)] is v]


def trace(question: Question, part: Part, answer: Value | None, verdict: Verdict,
          values: list[Value], answered: set[tuple[str, str]], table: Judgements
          ) -> Trace | None:
    """Trace ``answer`` through ``question``'s chain, or None when there is nothing to trace.

    ``values`` are the submission's values; ``answered`` the (file, name) of every value bound
    as some question's answer, which no step may claim.
    """
    chain = question.chain
    if chain is None or answer is None or verdict.status not in ("correct", "incorrect"):
        return None
    position = next(k for k, v in enumerate(values) if v is answer)
    if answer.cell is None and any(v.file == answer.file and v.name == answer.name
                                   for v in values[position + 1:]):
        return None  # a value a script later overwrote: which steps stood then is not known
    pool = read_variables(question, part,
                           _candidates(question, answer, values, table.assignment), table)
    taken = set(answered)
    own = [v for v in pool if v.file == answer.file]
    found = by_name(question, part, own, taken, table)
    for step_id, finding in by_name(question, part, pool[len(own):], taken, table).items():
        found.setdefault(step_id, finding)  # the answer's own file first, whatever the name
    if verdict.status == "incorrect":
        _by_value(question, part, pool, taken, found, table)
    ordered = tuple(found[s.id] for s in chain.steps if s.id in found)
    wrong = [f for f in ordered if not f.check.right]
    if verdict.status == "correct":
        return Trace(harmless=tuple(f for f in wrong if f.how == "name")[:1])
    culprits = [f for f in wrong if _propagates(f, ordered, chain.steps[-1].key)]
    if culprits:
        return Trace(first_wrong=culprits[0])
    if verdict.shape_problem:  # (its shape says what broke: a T written as a column)
        return Trace()
    return Trace(chain_break=_chain_break(chain.steps, found, chain.end, answer.name))


def _propagates(wrong: StepFinding, ordered: tuple[StepFinding, ...], last_key: str) -> bool:
    """Whether a wrong step's error may reach the answer: the chain's last step for its
    instance (for a shared step, for every instance) was not found right.  A sign slip in a
    Jacobian row that the contact does not transmit leaves that finger's term right, and is
    not where the answer broke."""
    ends = {f.step.instance: f.check.right for f in ordered if f.step.key == last_key}
    if wrong.step.instance is not None:
        return not ends.get(wrong.step.instance, False)
    return not ends or not all(ends.values())


def _by_value(question: Question, part: Part, pool: list[Value], taken: set[tuple[str, str]],
              found: dict[str, StepFinding], table: Judgements) -> None:
    """Steps not found by name: first a value equal to the reference step, then one of its
    shape that is off in a few entries."""
    wants = {s.id: table.truth.step_stand_in(question, part, s)
             for s in question.chain.steps}
    missing = [s for s in question.chain.steps if s.id not in found and wants[s.id] is not None]
    checks: dict[tuple[str, int], StepCheck] = {}
    matrices = [None if (value.file, value.name) in taken else as_matrix(value.value)
                for value in (pool if missing else ())]
    for step in missing:
        want = wants[step.id]
        few = few_entries(want)
        for index, (value, matrix) in enumerate(zip(pool, matrices)):
            if matrix is None:
                continue
            forms = [matrix] + ([matrix.T] if step.transpose else [])
            if not any(f.shape == want.shape and zeros_missed(f, want, question) <= few
                       for f in forms):
                continue  # not of its shape, or too many zeros where the step has none
            result = table.step(value.value, step, question, part)
            if result is not None:
                checks[(step.id, index)] = result
    right_somewhere = {index for (_, index), result in checks.items() if result.right}
    for near in (False, True):
        for step in missing:
            if step.id in found:
                continue
            best = None
            few = few_entries(wants[step.id])
            for (sid, index), result in checks.items():
                value = pool[index]
                if sid != step.id or (value.file, value.name) in taken:
                    continue
                if near and index in right_somewhere:
                    continue  # another step's right value (the left Jacobian), not this one
                fits = result.right if not near else (not result.shape_problem
                                                      and len(result.entries) <= few)
                if fits and (best is None or len(result.entries) < len(best[1].entries)):
                    best = (value, result)
            if best is not None:
                found[step.id] = StepFinding(step, best[0], best[1], "value")
                taken.add((best[0].file, best[0].name))


def _chain_break(steps: tuple[Step, ...], found: dict[str, StepFinding], end: str,
                 answer: str) -> str | None:
    """"Your Kb1 and Kb2 are right; Kbtotal is not their sum": said when every instance of
    the chain's last step was found and is right."""
    last = [s for s in steps if s.key == steps[-1].key]
    if not all(s.id in found and found[s.id].check.right for s in last):
        return None
    names = " and ".join(found[s.id].value.name for s in last)
    return f"your {names} {'are' if len(last) > 1 else 'is'} right; {end.format(answer=answer)}"


def trace_all(answers: Answers, judged: tuple[Judged, ...], table: Judgements
              ) -> dict[tuple[str, str], Trace | None]:
    """Stage 4 over a whole submission: each part's trace, within its question's budget."""
    values = answers.capture.values
    answered = {(a.source.file, a.source.name) for a in answers.bound.values()}
    traces = {}
    for found in judged:
        question = found.question
        for part, verdict in zip(question.parts, found.verdicts):
            answer = answers.get(question.id, part.name)
            value = values[answer.key] if answer is not None and answer.key >= 0 else None
            traces[(question.id, part.name)] = table.within(question.id, lambda: trace(
                question, part, value, verdict, values, answered, table),
                lambda why: Trace(cut=why))
    return traces
