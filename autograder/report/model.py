"""Stage 6 of grading, the report: what a submission's grading found, as data that the
renderers (:mod:`autograder.report.render`) and the JSON read.

:func:`assemble` puts the stages' results together: each question's verdict and points, and
for each part the student's answer (where it was found), its verdict, the reference's answer
(shown only when revealed), why a missing part's named values were not used, and the trace of
its steps.  :meth:`Report.student_view` is the one definition of what a student may see.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question, file_questions
from autograder.budget import oversized, printed
from autograder.course.overrides import Decision
from autograder.grading.bind import Answer, Answers, Source
from autograder.grading.trace import Trace
from autograder.grading.verdicts import Judged
from autograder.judging.chain import StepFinding
from autograder.judging.compare import specialised
from autograder.judging.judge import Verdict
from autograder.judging.sealed_truth import KIT_ONLY
from autograder.judging.truth import Truth
from autograder.report.failures import brief
from autograder.report.mathml import latex
from autograder.report.render import render
from autograder.sandbox import Figure, FileRun, RunError
from autograder.sandbox.inside import codec


@dataclass(frozen=True)
class PartResult:
    part: Part
    verdict: Verdict
    answer: Answer | None
    expected: Any  # the reference value; shown only when revealed
    unusable: tuple[str, ...] = ()  # no answer: why the values named like it were not used
    trace: Trace | None = None  # the answer's intermediate steps, where the chain has them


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
    notes: tuple[str, ...] = ()  # how binding decided: moved answers, names defined twice
    override: Decision | None = None  # a person's decision (see overrides.py)
    graded: tuple[str, float] | None = None  # the grader's (verdict, score) it replaced
    figures: tuple[int, ...] = ()  # the report's figures (by index) drawn for this question

    @property
    def source(self) -> Source | None:
        return next((p.answer.source for p in self.parts if p.answer), None)

    @property
    def source_names(self) -> str:
        """The names of the answers found where :attr:`source` is (``fint, fxmax``)."""
        first = self.source
        found = [p.answer.source.name for p in self.parts if p.answer and p.answer.source.name
                 and (p.answer.source.file, p.answer.source.cell) == (first.file, first.cell)]
        return ", ".join(dict.fromkeys(found))

    @property
    def reading(self) -> dict[str, str]:
        return {k: v for p in self.parts for k, v in p.verdict.reading.items()}

    @property
    def pending(self) -> tuple[PartResult, ...]:
        """The parts that wait for a person: left needs-review, and not decided."""
        if self.override is not None and not self.override.stale:
            return ()
        return tuple(p for p in self.parts if p.verdict.status == "needs-review")


@dataclass(frozen=True)
class Report:
    submission: str
    title: str
    questions: tuple[QuestionResult, ...]
    errors: tuple[RunError, ...]
    runs: tuple[FileRun, ...]
    reveal: bool
    notices: tuple[str, ...] = ()  # about the submission as a whole: lateness, versions
    pages: tuple[tuple[str, str], ...] = ()  # (what, relative link) of pages beside it
    student: bool = False  # the student view: no expected value is left in it (student_view)
    figures: tuple[Figure, ...] = ()  # the plots the hand-in's files drew
    figure_folder: str | None = None  # where they (and PDF write-ups) are, beside the report

    def figure_path(self, index: int) -> str | None:
        """Where figure ``index`` is, relative to the report (None until it is written)."""
        return None if self.figure_folder is None else \
            f"{self.figure_folder}/figure-{index + 1}.png"

    @property
    def unplaced_figures(self) -> tuple[int, ...]:
        """The figures no question claims, for a section of their own."""
        placed = {i for q in self.questions for i in q.figures}
        return tuple(i for i in range(len(self.figures)) if i not in placed)

    @property
    def score(self) -> float:
        return round(sum(q.score for q in self.questions), 6)

    @property
    def max_score(self) -> float:
        """The points of the questions that are not a bonus: a score may be above it."""
        return sum(q.question.points for q in self.questions if not q.question.bonus)

    @property
    def bonus_note(self) -> str:
        """What the score line says of the bonus questions, if there are any."""
        bonus = [q.question.id for q in self.questions if q.question.bonus]
        if not bonus:
            return ""
        verb = "is a bonus: its points add" if len(bonus) == 1 else \
            "are bonuses: their points add"
        return f"{', '.join(bonus)} {verb} to the score, not to the maximum"

    @property
    def score_note(self) -> str:
        """What the score line adds in brackets: the bonus, and the points still waiting."""
        return "; ".join(note for note in (self.bonus_note, self.waiting_note) if note)

    @property
    def waiting_note(self) -> str:
        """What the score line says of the points it does not hold yet: those of parts the
        kit leaves to the course's grader, and those a person decides ("" when none)."""
        waiting = [p for q in self.questions if not q.question.bonus for p in q.pending]
        later = sum(p.part.points for p in waiting if KIT_ONLY in p.verdict.notes)
        person = sum(p.part.points for p in waiting) - later
        said = ([f"{later:g} points are judged when you hand it in"] if later else []) + (
            [f"{person:g} points wait for a person"] if person else [])
        return "; ".join(said)

    def to_json(self) -> dict:
        """The report as JSON: what ``grade --format json`` prints."""
        return {
            "submission": self.submission,
            "score": self.score,
            "max_score": self.max_score,
            "questions": [_question_json(q, self.reveal, self.student)
                          for q in self.questions],
            "errors": [{"file": e.file, "kind": e.kind, "message": e.message, "line": e.line,
                        "cell": None if e.cell is None else e.cell + 1} for e in self.errors],
            "notices": list(self.notices),
            "figures": [{"file": f.file, "cell": None if f.cell is None else f.cell + 1,
                         "number": f.number, "path": self.figure_path(i)}
                        for i, f in enumerate(self.figures)],
        }

    def values(self) -> dict[str, list[dict]]:
        """Each question's parts (but written ones) with their answer and, revealed, expected
        value as value trees (see :mod:`~autograder.sandbox.inside.codec`), None where there
        is none: what ``graspgrade review`` prints in 2-D, as the text report prints them.
        (The JSON's LaTeX cannot be read back, and a matrix cannot be read on one line.)"""
        return {q.question.id: [
            {"part": p.part.name, "answer": _tree(p.answer.value) if p.answer else None,
             "expected": _tree(p.expected) if self.reveal else None}
            for p in q.parts if not p.part.answer_kind.textual] for q in self.questions}

    def student_view(self) -> "Report":
        """The report as a student may see it, wherever a student looks (``check``, the
        student kit, Gradescope's results.json, a batch's ``feedback/``): each verdict, where
        the answer was found, the student's own entries where it differs, the mistakes and
        the first wrong step with the student's entries there.

        No expected value is left in it, nor anything from which one follows (a scale
        factor, the reference's entries of a step): they are removed from the data, not
        only hidden, so no template and no JSON field can show them.  Its JSON has no
        ``expected`` keys at all."""
        return dataclasses.replace(self, reveal=False, student=True, questions=tuple(
            _student_question(q) for q in self.questions))

    def decided(self, decisions: dict[str, Decision]) -> "Report":
        """The report with a person's decisions: a question decided (and not stale) takes
        the decision's verdict and points, and keeps the grader's as ``graded``."""
        questions = []
        for q in self.questions:
            decision = decisions.get(q.question.id)
            if decision is not None:
                q = dataclasses.replace(q, override=decision) if decision.stale else \
                    dataclasses.replace(q, override=decision, graded=(q.verdict, q.score),
                                        verdict=decision.override.verdict,
                                        score=decision.override.score)
                q = dataclasses.replace(q, feedback=feedback(q, self.reveal))
            questions.append(q)
        return dataclasses.replace(self, questions=tuple(questions))


def _latex(values: list[Any]) -> str | None:
    present = [v for v in values if v is not None]
    if not present:
        return None
    return latex(present[0] if len(present) == 1 else sp.Tuple(*present))


def _student_question(q: QuestionResult) -> QuestionResult:
    """``q`` without the reference's values, with its feedback in the student's words."""
    parts = tuple(dataclasses.replace(
        p, expected=None, trace=p.trace and _student_trace(p.trace),
        verdict=dataclasses.replace(p.verdict, revealing=(), diff=tuple(
            dataclasses.replace(d, expected=None) for d in p.verdict.diff)))
        for p in q.parts)
    shown = dataclasses.replace(q, parts=parts)
    return dataclasses.replace(shown, feedback=feedback(shown, reveal=False))


def _student_trace(found: Trace) -> Trace:
    def own(step: StepFinding) -> StepFinding:
        return dataclasses.replace(step, check=dataclasses.replace(step.check, expected=()))

    return dataclasses.replace(found, first_wrong=found.first_wrong and own(found.first_wrong),
                               harmless=tuple(own(s) for s in found.harmless))


def _without_expected(shown: dict) -> dict:
    """A JSON object of the student view: its ``expected`` key is left out, not null."""
    return {k: v for k, v in shown.items() if k != "expected"}


def _question_json(q: QuestionResult, reveal: bool, student: bool) -> dict:
    source = q.source
    shown = {
        "id": q.question.id,
        "title": q.question.title,
        "verdict": q.verdict,
        "score": q.score,
        "max_score": q.question.points,
        "bonus": q.question.bonus,
        "mistakes": list(q.mistakes),
        "source": {"file": source.file, "name": source.name,
                   "cell": None if source.cell is None else source.cell + 1}
        if source else {"file": None, "name": None, "cell": None},
        "reading": q.reading,
        "feedback": q.feedback,
        "answer": _latex([p.answer.value for p in q.parts
                          if p.answer and not p.part.answer_kind.textual]) or "",
        "written": "\n\n".join(p.answer.value for p in q.parts
                                if p.answer and p.part.answer_kind.textual) or None,
        "expected": _latex([p.expected for p in q.parts if not p.part.answer_kind.textual])
        if reveal else None,
        "first_wrong_step": next((_step_json(p.trace.first_wrong, reveal, student)
                                  for p in q.parts if p.trace and p.trace.first_wrong), None),
        "override": override_json(q),
        "figures": [i + 1 for i in q.figures],
    }
    return _without_expected(shown) if student else shown


def _tree(value: Any) -> list | None:
    if value is None:
        return None
    try:
        return codec.encode(value)
    except codec.CodecError as exc:  # said in its place, as an answer too large to show is
        return codec.encode(f"(not shown: {exc})")


def override_json(q: QuestionResult) -> dict | None:
    if q.override is None:
        return None
    o = q.override.override
    return {"verdict": o.verdict, "score": o.score, "comment": o.comment, "by": o.by,
            "at": o.at, "stale": q.override.stale,
            "graded": {"verdict": q.graded[0], "score": q.graded[1]} if q.graded else None}


def _bounded(value: Any, width: int = 200) -> str:
    text = printed(sp.sstr, value)
    return text if len(text) <= width else text[:width - 1] + "…"


def _step_json(found: StepFinding, reveal: bool, student: bool) -> dict:
    """A step in the report's JSON: entries 1-based, the reference's entries only revealed
    (and no ``expected`` key in the student view)."""
    check = found.check
    shown = {"step": found.step.id, "what": found.step.what, "name": found.value.name,
            "file": found.value.file,
            "cell": None if found.value.cell is None else found.value.cell + 1,
            "entries": [[i + 1, j + 1] for i, j in check.entries],
            "got": [_bounded(g) for g in check.got],
            "expected": [_bounded(e) for e in check.expected] if reveal else None,
            "problem": check.shape_problem}
    return _without_expected(shown) if student else shown


def feedback(q: QuestionResult, reveal: bool) -> str:
    """One question's feedback sentences (the JSON's "feedback")."""
    return render("report/feedback.txt.j2", status=q.verdict, parts=q.parts,
                  sentences=q.sentences, errors=[brief(e) for e in q.errors],
                  multipart=len(q.parts) > 1,
                  reveal=reveal, notes=q.notes, question=q.question, decision=q.override,
                  graded=q.graded).strip()


def assemble(answers: Answers, judged: tuple[Judged, ...], traces: dict[tuple[str, str], Any],
             points: dict[str, float], assignment: Assignment, truth: Truth, *,
             reveal: bool) -> Report:
    """Stage 6: the report of a submission from what the stages found."""
    drawn = tuple(answers.capture.figures)
    results = []
    for found in judged:
        question = found.question
        parts = []
        codes: dict[str, str] = {}  # each mistake code: the noun of the part it is about
        for part, verdict in zip(question.parts, found.verdicts):
            for code in verdict.mistakes:
                codes.setdefault(code, part.answer_kind.noun)
            answer = answers.get(question.id, part.name)
            too_big = oversized(answer.value) if answer is not None else None
            if too_big:
                answer = dataclasses.replace(answer, value=f"(not shown: {too_big})")
            parts.append(PartResult(part, verdict, answer, _compared(truth.shown(question, part),
                                                                     question, verdict),
                                    answers.unused.get((question.id, part.name), ())
                                    if answer is None else (),
                                    traces.get((question.id, part.name))))
        sentences = tuple((c, assignment.sentence(c, noun)) for c, noun in codes.items())
        result = QuestionResult(question, found.status, points[question.id], tuple(parts),
                                tuple(codes), sentences, found.errors, "",
                                answers.notes.get(question.id, ()),
                                figures=_drawn_for(question, parts, drawn, assignment,
                                                   answers.capture.headed))
        results.append(dataclasses.replace(result, feedback=feedback(result, reveal)))
    return Report(answers.submission, assignment.title, tuple(results),
                  tuple(answers.capture.errors), answers.capture.runs, reveal,
                  notices=answers.capture.notices, figures=drawn)


def _compared(expected: Any, question: Question, verdict: Verdict) -> Any:
    """The reference's answer in the form the student's was compared with: with the
    specialisations (``link = 1``) that the comparison applied, so that an answer written
    with link = 1 is shown beside the expected one with link = 1 too."""
    if expected is None or not verdict.special:
        return expected
    return specialised(expected, question.specialisations, verdict.special)


def _drawn_for(question: Question, parts: list[PartResult], drawn: tuple[Figure, ...],
               assignment: Assignment, headed: set[tuple[str, str]]) -> tuple[int, ...]:
    """The figures a question's TA should see beside its verdict: those drawn in its section
    (of a notebook, or of a script whose comments name questions); for a question none was
    drawn in, those the file its answer came from, or a file whose name points at it, drew
    outside every section; and for a written answer still without one, those such a file
    without a heading of the question drew anywhere (the course's one plotting cell under
    the heading of the next question: what the student writes about)."""
    files = {p.answer.source.file for p in parts if p.answer}
    its_files = [i for i, f in enumerate(drawn)
                 if f.file in files or question.id in file_questions(f.file, assignment)]
    written = any(p.part.answer_kind.textual for p in parts)
    unheaded = [i for i in its_files if (drawn[i].file, question.id) not in headed]
    tiers = ([i for i, f in enumerate(drawn) if f.section == question.id],
             [i for i in its_files if drawn[i].section is None], unheaded if written else [])
    return tuple(next((tier for tier in tiers if tier), ()))
