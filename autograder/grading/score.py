"""Stage 4, score: points per question from the verdicts, and the report's data.

Credit per part comes from the judge (1 for correct, the assignment's partial fraction for a
recognised mistake, else 0); a question's verdict summarises its parts.  A question with no
answer whose file failed is an ``error`` and carries that failure; one with no answer at all
is ``missing`` and says which names are looked for.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import sympy as sp

from autograder.authoring.assignment import Assignment, Part, Question, file_questions
from autograder.grading.bind import GUESS_LIMIT, Answer, Answers, Source, unusable
from autograder.budget import oversized, printed
from autograder.judging.judge import Judgements, Verdict, oriented
from autograder.judging.kinds import coerce, kind_of
from autograder.course.overrides import Decision
from autograder.report.render import render
from autograder.sandbox import FileRun, RunError
from autograder.grading.trace import StepFinding, Trace, trace

if TYPE_CHECKING:
    from autograder.authoring.catalogue import Expected

SINGULAR_WORDS = ("invertible", "singular", "det == 0")


@dataclass(frozen=True)
class PartResult:
    part: Part
    verdict: Verdict
    answer: Answer | None
    expected: Any  # the reference value; shown only when revealed
    unusable: tuple[str, ...] = ()  # a missing part: why values of its names were not used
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
    notices: tuple[str, ...] = ()  # about the submission as a whole: lateness, versions
    pages: tuple[tuple[str, str], ...] = ()  # (what, relative link) of pages beside it
    student: bool = False  # the student view: no expected value is left in it (student_view)

    @property
    def score(self) -> float:
        return round(sum(q.score for q in self.questions), 6)

    @property
    def max_score(self) -> float:
        return sum(q.question.points for q in self.questions)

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
        }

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
                q = dataclasses.replace(q, feedback=_feedback(q, self.reveal))
            questions.append(q)
        return dataclasses.replace(self, questions=tuple(questions))


def _latex(values: list[Any]) -> str | None:
    present = [v for v in values if v is not None]
    if not present:
        return None
    return printed(sp.latex, present[0] if len(present) == 1 else sp.Tuple(*present))


def _student_question(q: QuestionResult) -> QuestionResult:
    """``q`` without the reference's values, with its feedback in the student's words."""
    parts = tuple(dataclasses.replace(
        p, expected=None, trace=p.trace and _student_trace(p.trace),
        verdict=dataclasses.replace(p.verdict, revealing=(), diff=tuple(
            dataclasses.replace(d, expected=None) for d in p.verdict.diff)))
        for p in q.parts)
    shown = dataclasses.replace(q, parts=parts)
    return dataclasses.replace(shown, feedback=_feedback(shown, reveal=False))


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
        "mistakes": list(q.mistakes),
        "source": {"file": source.file, "name": source.name,
                   "cell": None if source.cell is None else source.cell + 1}
        if source else {"file": None, "name": None, "cell": None},
        "reading": q.reading,
        "feedback": q.feedback,
        "answer": _latex([p.answer.value for p in q.parts if p.answer]) or "",
        "expected": _latex([p.expected for p in q.parts]) if reveal else None,
        "first_wrong_step": next((_step_json(p.trace.first_wrong, reveal, student)
                                  for p in q.parts if p.trace and p.trace.first_wrong), None),
        "override": override_json(q),
    }
    return _without_expected(shown) if student else shown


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


def judge_all(answers: Answers, assignment: Assignment, table: Judgements
              ) -> dict[tuple[str, str], Verdict]:
    """Stage 3 over a whole submission: a verdict for every part, bound or not.

    A value found only by its content among many unnamed variants of it is not credited
    (that is guessing); a part with no value whose answer the output states in words is not
    missing either.  A person decides both."""
    verdicts = {}
    for question in assignment.questions:
        for part in question.parts:
            answer = answers.get(question.id, part.name)
            if answer is None:
                verdict = _printed(question, part, answers)
            elif answer.guesses > GUESS_LIMIT:
                how = ("found only by its value" if answer.how == "content" else
                       f"an earlier value of {answer.source.name}")
                verdict = Verdict(question.id, part.name, "needs-review", notes=(
                    f"{how}, among {answer.guesses} values of the hand-in that are this "
                    "answer or variants of it; leave the one you mean under its name",))
            else:
                verdict = table.verdict(answer.key, answer.value, question, part)
            verdicts[(question.id, part.name)] = verdict
    return _one_reading(verdicts, answers, assignment, table)


def _one_reading(verdicts: dict[tuple[str, str], Verdict], answers: Answers,
                 assignment: Assignment, table: Judgements) -> dict[tuple[str, str], Verdict]:
    """A hand-in reads its symbols one way throughout.  A matrix answer shows how (``r`` is
    the half-width when ``R`` is the fingertip radius); a lone scalar cannot: ``r_crit = r``
    is the radius itself unless a matrix answer of the same hand-in reads ``r`` as ``w``.
    A scalar answer read in a way no matrix answer confirms is judged with its symbols as
    they are; an answer that is only the unknown it solves for is never right."""
    parts = {(q.id, p.name): p for q in assignment.questions for p in q.parts}
    targets: dict[str, set[str]] = {}  # each symbol of the right matrices: what it was read as
    for key, verdict in verdicts.items():
        answer = answers.get(*key)
        if kind_of(parts[key]).structured and verdict.status == "correct" and answer is not None:
            for symbol in coerce(parts[key], answer.value).free_symbols:
                targets.setdefault(symbol.name, set()).add(
                    verdict.reading.get(symbol.name, symbol.name))
    shown = {(k, next(iter(v))) for k, v in targets.items() if len(v) == 1}
    for question in assignment.questions:
        for part in question.parts:
            key = (question.id, part.name)
            verdict, answer = verdicts[key], answers.get(*key)
            if kind_of(part).structured or verdict.status != "correct" or answer is None:
                continue
            if set(verdict.reading.items()) <= shown:
                continue
            literal = table.literally(answer.value, question, part)
            unknown = part.unknown
            if unknown and coerce(part, oriented(answer.value, part, assignment)) \
                    == sp.Symbol(unknown):
                literal = dataclasses.replace(literal, status="incorrect", credit=0.0, details=(
                    f"{answer.source.name} is {unknown} itself, the unknown to solve for",))
            verdicts[key] = literal
    return verdicts


def _printed(question: Question, part: Part, answers: Answers) -> Verdict:
    """``missing``, unless a printed line names the answer: then a person reads it."""
    hints = [h.lower() for h in question.output_hints]
    for run in answers.capture.runs if hints else ():
        for line in run.output.splitlines():
            if any(h in line.lower() for h in hints):
                quoted = " ".join(line.split())[:160]
                return Verdict(question.id, part.name, "needs-review", notes=(
                    f"no value holds the answer, but {run.file} prints {quoted!r}; "
                    f"assign it to {part.names[0]} to have it graded",))
    return Verdict(question.id, part.name, "missing")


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


SCRIPT_SYNTAX = re.compile(r"(?P<message>.*) \(line (?P<line>\d+)(?:, column \d+)?\)")
"""A script's syntax error as the sandbox words it: "invalid syntax (line 12, column 5)"."""
CELL_LINE = re.compile(r"\s*Cell In\[\d+\], line (?P<line>\d+)")
SYNTAX_NAME = re.compile(r"(?:SyntaxError|IndentationError|TabError): (?P<message>.*?)"
                         r"(?: \([^()]*, line \d+\))?$")
"""IPython's lines of a cell's syntax error: where in the cell it is, and the message (the
temporary file its last line names is dropped)."""


def brief(error: RunError) -> str:
    """A failure as Python prints it, for beside a question: the file (and a notebook's
    cell), the line, the kind and the message; a syntax error also its line of code, on a
    line of its own."""
    lines = [line for line in error.message.splitlines() if line.strip()]
    line, text, code = error.line, lines[-1] if lines else "", None
    if error.kind == "syntax" and lines:
        line, text, code = _syntax(lines, line, text)
    where = error.file if error.cell is None else f"{error.file}, cell {error.cell + 1}"
    head = f"{where}{f', line {line}' if line else ''}: {error.kind}: {text}"
    return head if code is None else f"{head}\n    {code.strip()}"


def _syntax(lines: list[str], line: int | None, text: str) -> tuple[int | None, str, str | None]:
    """A syntax error's line, message and line of code, from a script's wording or from
    IPython's traceback of a cell."""
    script = SCRIPT_SYNTAX.fullmatch(lines[0])
    if script:
        return line or int(script["line"]), script["message"], (lines[1:] or [None])[0]
    code = None
    for i, each in enumerate(lines):
        at = CELL_LINE.fullmatch(each)
        if at:
            line, code = int(at["line"]), (lines[i + 1:] or [None])[0]
    named = next((m for m in map(SYNTAX_NAME.search, lines) if m), None)
    return line, named["message"] if named else text, code


def _feedback(q: QuestionResult, reveal: bool) -> str:
    """One question's feedback sentences (the JSON's "feedback")."""
    return render("report/feedback.txt.j2", status=q.verdict, parts=q.parts,
                  sentences=q.sentences, errors=[brief(e) for e in q.errors],
                  multipart=len(q.parts) > 1,
                  reveal=reveal, notes=q.notes, question=q.question, decision=q.override,
                  graded=q.graded).strip()


def score(answers: Answers, verdicts: dict[tuple[str, str], Verdict], assignment: Assignment,
          table: Judgements, *, reveal: bool) -> Report:
    """Stage 4: points, verdicts and feedback for every question; the intermediate steps are
    traced within each question's budget in ``table``."""
    expected = table.expected
    results = []
    values = answers.capture.values
    answered = {(a.source.file, a.source.name) for a in answers.bound.values()}
    for question in assignment.questions:
        own = [verdicts[(question.id, part.name)] for part in question.parts]
        errors = _related_errors(question, own, answers, assignment)
        parts = []
        codes: dict[str, str] = {}  # each mistake code: the noun of the part it is about
        for part, verdict in zip(question.parts, own):
            if verdict.status in ("missing", "incorrect") and not verdict.mistakes:
                hints = _failure_hints(part, errors, expected, question.id)
                if hints:
                    verdict = dataclasses.replace(verdict, mistakes=hints)
            for code in verdict.mistakes:
                codes.setdefault(code, kind_of(part).noun)
            answer = answers.get(question.id, part.name)
            found = table.within(question.id, lambda: trace(
                question, part, answer and values[answer.key], verdict, values, answered,
                table), lambda why: Trace(cut=why))
            shown = answer
            too_big = oversized(answer.value) if answer is not None else None
            if too_big:
                shown = dataclasses.replace(answer, value=f"(not shown: {too_big})")
            parts.append(PartResult(part, verdict, shown,
                                    expected.answer(question.id, part.name),
                                    unusable(answers.capture, question, part, assignment,
                                             expected)
                                    if verdict.status == "missing" else (), found))
        points = sum(p.part.points * p.verdict.credit for p in parts)
        sentences = tuple((c, assignment.sentence(c, noun)) for c, noun in codes.items())
        status = _summary(parts, errors)
        result = QuestionResult(question, status, round(points, 6), tuple(parts),
                                tuple(codes), sentences, errors, "",
                                answers.notes.get(question.id, ()))
        results.append(dataclasses.replace(result, feedback=_feedback(result, reveal)))
    return Report(answers.submission, assignment.title, tuple(results),
                  tuple(answers.capture.errors), answers.capture.runs, reveal)
