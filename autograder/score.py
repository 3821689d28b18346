"""Stage 4, score: points per question from the verdicts, and the report's data.

Credit per part comes from the judge (1 for correct, the assignment's partial fraction for a
recognised mistake, else 0); a question's verdict summarises its parts.  A question with no
answer whose file failed is an ``error`` and carries that failure; one with no answer at all
is ``missing`` and says which names are looked for.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import sympy as sp

from autograder.assignment import Assignment, Part, Question
from autograder.bind import Answer, Answers, Source, file_questions, unusable
from autograder.expected import Expected
from autograder.judge import Verdict, judge_part
from autograder.render import render
from autograder.run import FileRun, RunError

SINGULAR_WORDS = ("invertible", "singular", "det == 0")


@dataclass(frozen=True)
class PartResult:
    part: Part
    verdict: Verdict
    answer: Answer | None
    expected: Any  # the reference value; shown only when revealed
    unusable: tuple[str, ...] = ()  # a missing part: why values of its names were not used


@dataclass(frozen=True)
class QuestionResult:
    question: Question
    verdict: str
    score: float
    parts: tuple[PartResult, ...]
    mistakes: tuple[str, ...]
    sentences: tuple[tuple[str, str], ...]  # (code, sentence)
    errors: tuple[RunError, ...]
    feedback: str

    @property
    def source(self) -> Source | None:
        return next((p.answer.source for p in self.parts if p.answer), None)

    @property
    def reading(self) -> dict[str, str]:
        return {k: v for p in self.parts for k, v in p.verdict.reading.items()}


@dataclass(frozen=True)
class Report:
    submission: str
    title: str
    questions: tuple[QuestionResult, ...]
    errors: tuple[RunError, ...]
    runs: tuple[FileRun, ...]
    reveal: bool

    @property
    def score(self) -> float:
        return round(sum(q.score for q in self.questions), 6)

    @property
    def max_score(self) -> float:
        return sum(q.question.points for q in self.questions)

    def to_json(self) -> dict:
        """The report as DESIGN.md's JSON contract."""
        return {
            "submission": self.submission,
            "score": self.score,
            "max_score": self.max_score,
            "questions": [_question_json(q, self.reveal) for q in self.questions],
            "errors": [{"file": e.file, "kind": e.kind, "message": e.message}
                       for e in self.errors],
        }


def _latex(values: list[Any]) -> str | None:
    present = [v for v in values if v is not None]
    if not present:
        return None
    return sp.latex(present[0] if len(present) == 1 else sp.Tuple(*present))


def _question_json(q: QuestionResult, reveal: bool) -> dict:
    source = q.source
    return {
        "id": q.question.id,
        "title": q.question.title,
        "verdict": q.verdict,
        "score": q.score,
        "max_score": q.question.points,
        "mistakes": list(q.mistakes),
        "source": {"file": source.file, "name": source.name,
                   "cell": None if source.cell is None else source.cell + 1}
        if source else {"file": None, "name": None, "cell": None},
        "reading": q.reading,
        "feedback": q.feedback,
        "answer": _latex([p.answer.value for p in q.parts if p.answer]) or "",
        "expected": _latex([p.expected for p in q.parts]) if reveal else None,
    }


def judge_all(answers: Answers, assignment: Assignment, expected: Expected
              ) -> dict[tuple[str, str], Verdict]:
    """Stage 3 over a whole submission: a verdict for every part, bound or not."""
    verdicts = {}
    for question in assignment.questions:
        for part in question.parts:
            answer = answers.get(question.id, part.name)
            verdicts[(question.id, part.name)] = (
                judge_part(answer.value, question, part, assignment, expected)
                if answer else Verdict(question.id, part.name, "missing"))
    return verdicts


def _related_errors(question: Question, verdicts: list[Verdict], answers: Answers,
                    assignment: Assignment) -> tuple[RunError, ...]:
    """The failures that may explain this question's result.

    A failure of a file whose name points at the question always counts.  In a submission
    of one script, its failure also counts for questions it left unanswered, or answered
    wrongly for no recognised reason (a crash midway leaves half-built values behind).
    """
    errors = [e for e in answers.capture.errors if e.kind != "output-limit"]
    mine = [e for e in errors if e.section == question.id
            or e.section is None and question.id in file_questions(e.file, assignment)]
    if mine:
        return tuple(mine)
    scripts = {r.file for r in answers.capture.runs} | {e.file for e in errors}
    unexplained = any(v.status == "missing" or (v.status == "incorrect" and not v.mistakes)
                      for v in verdicts)
    unsectioned = tuple(e for e in errors if e.section is None)
    return unsectioned if len(scripts) == 1 and unexplained else ()


def _failure_hints(part: Part, errors: tuple[RunError, ...], expected: Expected,
                   qid: str) -> tuple[str, ...]:
    """Mistake codes whose reference computation fails the way the student's file did."""
    failures = expected.failures.get(f"{qid}/{part.name}", {})
    if any(w in e.message for e in errors for w in SINGULAR_WORDS):
        return tuple(code for code, why in failures.items() if "singular" in why)
    return ()


def _summary(parts: list[PartResult], errors: tuple[RunError, ...]) -> str:
    statuses = {p.verdict.status for p in parts}
    credits = [p.verdict.credit for p in parts]
    if statuses == {"correct"}:
        return "correct"
    if any(c > 0 for c in credits):
        return "partial"
    if "needs-review" in statuses:
        return "needs-review"
    if statuses == {"missing"}:
        return "error" if errors else "missing"
    return "incorrect"


def score(answers: Answers, verdicts: dict[tuple[str, str], Verdict], assignment: Assignment,
          expected: Expected, *, reveal: bool) -> Report:
    """Stage 4: points, verdicts and feedback for every question."""
    results = []
    for question in assignment.questions:
        own = [verdicts[(question.id, part.name)] for part in question.parts]
        errors = _related_errors(question, own, answers, assignment)
        parts = []
        codes: list[str] = []
        for part, verdict in zip(question.parts, own):
            if verdict.status in ("missing", "incorrect") and not verdict.mistakes:
                hints = _failure_hints(part, errors, expected, question.id)
                if hints:
                    verdict = dataclasses.replace(verdict, mistakes=hints)
            codes += [c for c in verdict.mistakes if c not in codes]
            parts.append(PartResult(part, verdict, answers.get(question.id, part.name),
                                    expected.answer(question.id, part.name),
                                    unusable(answers.capture, part)
                                    if verdict.status == "missing" else ()))
        points = sum(p.part.points * p.verdict.credit for p in parts)
        sentences = tuple((c, assignment.mistakes.get(c, c)) for c in codes)
        status = _summary(parts, errors)
        feedback = render("report/feedback.txt.j2", status=status, parts=parts,
                          sentences=sentences, errors=errors, multipart=len(parts) > 1,
                          reveal=reveal).strip()
        results.append(QuestionResult(question, status, round(points, 6), tuple(parts),
                                      tuple(codes), sentences, errors, feedback))
    return Report(answers.submission, assignment.title, tuple(results),
                  tuple(answers.capture.errors), answers.capture.runs, reveal)
