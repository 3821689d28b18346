"""Stage 3 of grading, judge: a verdict for every part of every question, bound or not, and
each question's own verdict.

A bound answer is judged through the table (:class:`autograder.judging.judge.Judgements`),
which binding already asked about it.  A value found only by its content among many unnamed
variants of it is not credited (that is guessing), and a part with no value whose answer the
output states in words is not missing either: a person decides both.  A hand-in reads its
symbols one way throughout, so a scalar answer read in a way no matrix answer confirms is
judged with its symbols as they are.  The run's failures that may explain a question's result
are attached to it; a question with no answer whose file failed is an ``error``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from autograder.authoring.assignment import Assignment, Part, Question, file_questions
from autograder.grading.bind import GUESS_LIMIT, OWN_LIMIT, Answer, Answers
from autograder.judging.judge import Judgements, Verdict
from autograder.judging.kinds import coerce
from autograder.sandbox import RunError

SINGULAR_WORDS = ("invertible", "singular", "det == 0")


@dataclass(frozen=True)
class Judged:
    """One question judged: a verdict per part (in the question's order), the failures of the
    run that may explain them, and the question's own verdict."""

    question: Question
    verdicts: tuple[Verdict, ...]
    errors: tuple[RunError, ...]
    status: str  # correct | partial | incorrect | needs-review | missing | error


def judge(answers: Answers, assignment: Assignment, table: Judgements) -> tuple[Judged, ...]:
    """Stage 3 over a whole submission, question by question."""
    verdicts = {}
    for question in assignment.questions:
        for part in question.parts:
            answer = answers.get(question.id, part.name)
            if answer is None:
                verdict = _printed(question, part, answers)
            elif answer.how == "own name":
                verdict = _own_name(question, part, answer, answers)
            elif answer.guesses > GUESS_LIMIT:
                how = ("found only by its value" if answer.how == "content" else
                       f"an earlier value of {answer.source.name}")
                verdict = Verdict(question.id, part.name, "needs-review", notes=(
                    f"{how}, among {answer.guesses} values of the hand-in that are this "
                    "answer or variants of it; leave the one you mean under its name",))
            else:
                verdict = table.verdict(answer.key, answer.value, question, part,
                                        _others(answers, question, part, table))
                if answer.earlier_right and verdict.status != "correct":
                    verdict = dataclasses.replace(verdict, status="needs-review", notes=(
                        *verdict.notes, f"the last value of {answer.source.name} under the "
                        f"heading of {question.id} is graded, and an earlier value there is "
                        "right: a person decides which is your answer (leave only that one "
                        "under the heading and it is graded)"))
            verdicts[(question.id, part.name)] = verdict
    verdicts = _one_reading(verdicts, answers, assignment, table)
    judged = []
    for question in assignment.questions:
        own = [verdicts[(question.id, part.name)] for part in question.parts]
        errors = _related_errors(question, own, answers, assignment)
        own = [_with_failure_hints(v, part, errors, table) for v, part in zip(own, question.parts)]
        judged.append(Judged(question, tuple(own), errors, _summary(question, own, errors)))
    return tuple(judged)


def _others(answers: Answers, question: Question, part: Part, table: Judgements
            ) -> dict[str, object] | None:
    """For a kind whose comparison sees the question's other parts (a placement judged with
    the quality it claims): their bound values, in their kinds' forms, by part name."""
    if not part.answer_kind.joint:
        return None
    found = {}
    for other in question.parts:
        bound = answers.get(question.id, other.name)
        if other is not part and bound is not None:
            found[other.name] = table.coerced(bound.key, bound.value, other)
    return found


def _one_reading(verdicts: dict[tuple[str, str], Verdict], answers: Answers,
                 assignment: Assignment, table: Judgements) -> dict[tuple[str, str], Verdict]:
    """A hand-in reads its symbols one way throughout.  A matrix answer shows how (``r`` is
    the half-width when ``R`` is the fingertip radius); a lone scalar cannot: ``r_crit = r``
    is the radius itself unless a matrix answer of the same hand-in reads ``r`` as ``w``.
    A scalar answer read in a way no matrix answer confirms is judged with its symbols as
    they are; an answer its kind calls trivial (the unknown it solves for) is never right."""
    parts = {(q.id, p.name): p for q in assignment.questions for p in q.parts}
    targets: dict[str, set[str]] = {}  # each symbol of the right matrices: what it was read as
    for key, verdict in verdicts.items():
        answer, kind = answers.get(*key), parts[key].answer_kind
        if kind.structured and kind.symbolic and verdict.status == "correct" and \
                answer is not None:
            for symbol in coerce(parts[key], answer.value).free_symbols:
                targets.setdefault(symbol.name, set()).add(
                    verdict.reading.get(symbol.name, symbol.name))
    shown = {(k, next(iter(v))) for k, v in targets.items() if len(v) == 1}
    for question in assignment.questions:
        for part in question.parts:
            key = (question.id, part.name)
            verdict, answer = verdicts[key], answers.get(*key)
            kind = part.answer_kind
            if kind.structured or verdict.status != "correct" or answer is None:
                continue
            if set(verdict.reading.items()) <= shown:
                continue
            literal = table.literally(answer.value, question, part)
            trivial = kind.trivial(coerce(part, kind.read(answer.value, part,
                                                          assignment.aliases)), part)
            if trivial:
                literal = dataclasses.replace(literal, status="incorrect", credit=0.0, details=(
                    f"{answer.source.name} {trivial}",))
            verdicts[key] = literal
    return verdicts


RELATION = ("=", "<", ">", "≈", "≤", "≥", "\\approx", "\\le", "\\ge")
"""What a line of prose states a result with (``r_crit = w``, ``mu > 1.0``)."""


def _printed(question: Question, part: Part, answers: Answers) -> Verdict:
    """``missing``, unless the answer is stated in words (:func:`_stated`): then a person
    reads it, quoted."""
    stated = _stated(question, part, answers)
    if stated is None:
        return Verdict(question.id, part.name, "missing")
    where = f"{stated[0]} {_quote(stated[1])}"
    return Verdict(question.id, part.name, "needs-review", notes=(
        f"no value holds the answer, but {where}; assign it to {part.names[0]} "
        "to have it graded" if part.names else f"no value holds the answer, but {where}",))


def _own_name(question: Question, part: Part, answer: Answer, answers: Answers) -> Verdict:
    """A right number under a name of the student's own: a person decides, told what the
    hand-in states of it in words too."""
    many = (f", one of {answer.guesses} numbers under names of your own there"
            if answer.guesses > OWN_LIMIT else "")
    stated = _stated(question, part, answers)
    also = "" if stated is None else f"; {stated[0]} {_quote(stated[1])}"
    return Verdict(question.id, part.name, "needs-review", notes=(
        f"{answer.source.name} in {answer.source.file} is right for it{many}, but it is a "
        f"name of your own, not {part.names[0]}{also}: a person decides whether it is your "
        f"answer (name it {part.names[0]} and it is graded)",))


def _stated(question: Question, part: Part, answers: Answers) -> tuple[str, str] | None:
    """Where the answer is stated in words, and the line: a printed line that names it, or
    a line of the question's prose (a write-up's section, a notebook's markdown, a labelled
    comment) that names it with a relation, or, for a part that takes ``prose``, any line
    of that prose with a number in it."""
    hints = [h.lower() for h in question.output_hints]
    for run in answers.capture.runs if hints and not part.answer_kind.textual else ():
        for line in run.output.splitlines():
            if any(h in line.lower() for h in hints):
                return f"{run.file} prints", line
    words = {*hints, *(n.lower() for n in part.names)}
    stated = None  # with ``prose``: the first line of the question's prose with a number
    for text in answers.capture.texts:
        if text.section != question.id or part.answer_kind.textual:
            continue
        for line in text.text.splitlines()[:2000]:
            lowered = line[:400].lower()
            if any(w in lowered for w in words) and any(r in lowered for r in RELATION):
                return f"{text.file} says", line
            if part.prose and stated is None and any(c.isdigit() for c in lowered):
                stated = (f"{text.file} says", line)
    return stated


def _quote(line: str) -> str:
    # (between quotation marks, as written: a repr doubled a LaTeX line's backslashes)
    cut = " ".join(line.split())
    return f"“{cut[:160]}{'…' if len(cut) > 160 else ''}”"


def _related_errors(question: Question, verdicts: list[Verdict], answers: Answers,
                    assignment: Assignment) -> tuple[RunError, ...]:
    """The failures that may explain this question's result.

    A failure of a file whose name points at the question always counts.  For a question
    left without an answer, so does the failure of a file that computes its steps, or that
    points at a question sharing its chain of steps (the Kj script stopped before the
    rolling fingertips' code ran).  In a submission of one script, its failure also counts
    for questions it left unanswered, or answered wrongly for no recognised reason (a crash
    midway leaves half-built values behind).
    """
    errors = [e for e in answers.capture.errors if e.kind != "output-limit"]
    if all(part.answer_kind.textual for part in question.parts):
        return ()  # prose: no run of code stood in its way
    mine = [e for e in errors if e.section == question.id
            or e.section is None and question.id in file_questions(e.file, assignment)]
    if mine:
        return tuple(mine)
    missing = any(v.status == "missing" for v in verdicts)
    if missing and question.chain is not None:
        steps = {n for s in question.chain.steps for n in s.names}
        computing = {v.file for v in answers.capture.values if v.name in steps}
        kin = {q.id for q in assignment.questions
               if q.chain is not None and q.chain.id == question.chain.id}
        stopped = [e for e in errors if e.section is None and (
            e.file in computing or file_questions(e.file, assignment) & kin)]
        if stopped:
            return tuple(stopped)
    scripts = {r.file for r in answers.capture.runs} | {e.file for e in errors}
    unexplained = missing or any(v.status == "incorrect" and not v.mistakes for v in verdicts)
    unsectioned = tuple(e for e in errors if e.section is None)
    return unsectioned if len(scripts) == 1 and unexplained else ()


def _with_failure_hints(verdict: Verdict, part: Part, errors: tuple[RunError, ...],
                        table: Judgements) -> Verdict:
    """A part without an answer, or wrong for no known reason, whose file failed the way the
    reference's computation fails with a mistake in it (a singular matrix) is named by that
    mistake."""
    if verdict.status not in ("missing", "incorrect") or verdict.mistakes:
        return verdict
    question = table.assignment.question(verdict.qid)
    failures = table.truth.failures(question, part)
    if not any(w in e.message for e in errors for w in SINGULAR_WORDS):
        return verdict
    hints = tuple(code for code, why in failures.items() if "singular" in why)
    return dataclasses.replace(verdict, mistakes=hints) if hints else verdict


def _summary(question: Question, verdicts: list[Verdict], errors: tuple[RunError, ...]
             ) -> str:
    """The question's verdict from its parts' (a part worth no points, checked but not
    scored, is reported on its own and leaves the question's verdict alone)."""
    scored = [v for part, v in zip(question.parts, verdicts) if part.points > 0]
    verdicts = scored or verdicts
    statuses = {v.status for v in verdicts}
    if statuses == {"correct"}:
        return "correct"
    if "needs-review" in statuses:
        return "needs-review"  # a person still decides a part: the question waits for them
    if any(v.credit > 0 for v in verdicts):
        return "partial"
    if statuses == {"missing"}:
        return "error" if errors else "missing"
    return "incorrect"
