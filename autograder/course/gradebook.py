"""A batch's rows as the TA's outputs: ``gradebook.csv``, ``grades.json`` and the summary.

Every row already carries the TA's decisions (applied when it was graded); what is worked
out here is the final total, after the late policy's penalty, and the notes a TA reads
beside it: decisions and the grader's verdicts they replaced, stale decisions, lateness,
versions set aside.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Iterable
from dataclasses import dataclass, field

from autograder.authoring.assignment import Assignment
from autograder.course.lms.grades import count
from autograder.course.overrides import Override, signed
from autograder.report.safetext import clause, csv_text


@dataclass
class Row:
    """One graded submission, as kept between runs (``state/rows/<submission>.json``)."""

    submission: str
    student: str
    total: float
    max: float
    status: str  # graded | error | needs-review
    questions: dict[str, dict] = field(default_factory=dict)  # id -> {score, verdict, ...}
    errors: list[str] = field(default_factory=list)
    hash: str = ""
    complete: bool = True  # False when the grader itself failed: a rerun grades it again
    students: list[dict[str, str]] = field(default_factory=list)  # name and ids, each
    late: bool = False
    penalty: float | None = 0.0  # points taken for lateness (None: a person must decide)
    notices: list[str] = field(default_factory=list)  # lateness, versions
    files: str = ""  # the hash of the files graded (what a TA's decision is made on)
    stale: list[str] = field(default_factory=list)  # what stale decisions were about


VERDICT_ORDER = ("correct", "partial", "incorrect", "missing", "error", "needs-review")
GRADES_FORMAT = 1


def final_total(row: "Row") -> float:
    """The row's total after the late penalty (never below 0)."""
    return max(0.0, round(row.total - (row.penalty or 0.0), 6))


def decision_notes(row: "Row") -> list[str]:
    """One sentence per decided question: what was decided, by whom, and what it replaced;
    or that a decision is stale and was not applied."""
    notes = []
    for qid, q in row.questions.items():
        decided = q.get("override")
        if not decided:
            continue
        who = signed(decided.get("by") or "", decided.get("at") or "")
        why = f": {clause(decided['comment'])}" if decided.get("comment") else ""
        if decided.get("stale"):
            notes.append(f"{qid}: the decision by {who} ({decided['verdict']}, "
                         f"{decided['score']:g}) was made on other files and is not applied; "
                         "review it again")
        else:
            graded = decided.get("graded") or {}
            notes.append(f"{qid}: overridden by {who} to {decided['verdict']} "
                         f"({decided['score']:g}), graded {graded.get('verdict', '?')} "
                         f"({graded.get('score', 0):g}){why}")
    return notes


def notes(row: "Row") -> list[str]:
    """Everything a TA should read beside the row's numbers."""
    return decision_notes(row) + list(row.notices) + (
        [] if row.penalty is not None else ["late penalty to decide by hand"])


def waiting(rows: list["Row"], unmatched: Iterable[Override]) -> list[str]:
    """One sentence for each kind of thing the batch leaves to a person."""
    review = [r.submission for r in rows if r.status == "needs-review"]
    stale = [f"{r.submission} {what}" for r in rows for what in r.stale]
    late = [r.submission for r in rows if r.penalty is None]
    lost = [f"{o.submission} ({o.about})" for o in unmatched]
    said = [(review, "submission needs review", "submissions need review"),
            (stale, "decision is stale (the files changed since)",
             "decisions are stale (the files changed since)"),
            (late, "late penalty to decide", "late penalties to decide"),
            (lost, "decision in overrides.toml names no submission of this batch",
             "decisions in overrides.toml name no submission of this batch")]
    return [f"{count(len(names), one, many)}: {', '.join(names[:10])}"
            + (", ..." if len(names) > 10 else "") for names, one, many in said if names]


def gradebook_csv(rows: list["Row"], assignment: Assignment) -> str:
    """One line per submission: totals (after the late penalty), a score and a verdict per
    question, status, lateness and notes."""
    ids = [q.id for q in assignment.questions]
    table = [["submission", "student", "total", "max",
              *[f"{i} {kind}" for i in ids for kind in ("score", "verdict")], "status",
              "late", "penalty", "notes"]]
    for row in sorted(rows, key=lambda r: r.submission):
        cells = []
        for qid in ids:
            q = row.questions.get(qid, {"score": 0, "verdict": "missing"})
            cells += [float(q["score"]), q["verdict"]]
        table.append([row.submission, row.student, final_total(row), float(row.max), *cells,
                      row.status, "yes" if row.late else "", row.penalty or 0.0,
                      "; ".join(notes(row))])
    return csv_text(table)


def grades_json(rows: list["Row"], assignment: Assignment) -> str:
    """The gradebook for other programs (``graspgrade export`` reads it): one row per
    student, so a group submission gives each of its students a row.  ``pending`` names
    what a person must still decide besides needs-review questions (a late penalty the
    policy cannot work out, a decision gone stale): until then the total is provisional."""
    out = []
    for row in sorted(rows, key=lambda r: r.submission):
        questions = {qid: {"score": float(q["score"]), "verdict": q["verdict"],
                           "mistakes": list(q.get("mistakes", [])),
                           "overridden": bool(q.get("override"))
                           and not q["override"].get("stale")}
                     for qid, q in row.questions.items()}
        pending = [f"a stale decision on {what}" for what in row.stale]
        pending += [] if row.penalty is not None else ["the late penalty"]
        shared = {"submission": row.submission, "student": row.student,
                  "total": final_total(row), "raw_total": float(row.total),
                  "max": float(row.max), "status": row.status, "late": row.late,
                  "penalty": row.penalty or 0.0, "questions": questions,
                  "warnings": notes(row), "pending": pending}
        for student in row.students or [{"name": row.student}]:
            out.append(shared | {
                "name": student.get("name", ""),
                "ids": {k: v for k, v in student.items() if k != "name" and v}})
    return json.dumps({"format": GRADES_FORMAT, "assignment": assignment.title,
                       "max_score": assignment.max_score,
                       "questions": [{"id": q.id, "title": q.title, "points": q.points,
                                      "bonus": q.bonus}
                                     for q in assignment.questions],
                       "rows": out}, indent=1, ensure_ascii=False) + "\n"


def summarise(rows: list["Row"], assignment: Assignment, renamed: Iterable[str] = (),
              unmatched: Iterable[Override] = ()) -> dict:
    """The numbers behind the class summary (the template draws them); ``renamed`` are the
    batch's renamed entries, ``unmatched`` the decisions naming no submission of it."""
    maximum = assignment.max_score or 1
    totals = {r.submission: final_total(r) for r in rows}
    bins = [0] * 10
    for total in totals.values():
        bins[min(9, int(10 * total / maximum))] += 1
    per_question = []
    for q in assignment.questions:
        counts = {v: 0 for v in VERDICT_ORDER}
        for row in rows:
            counts[row.questions.get(q.id, {}).get("verdict", "missing")] += 1
        per_question.append({"id": q.id, "title": q.title, "counts": counts})
    mistakes: dict[tuple[str, str], list[str]] = {}
    for row in rows:
        for qid, q in row.questions.items():
            for code in q.get("mistakes", []):
                mistakes.setdefault((qid, code), []).append(row.submission)
    common = sorted(({"question": qid, "code": code, "count": len(names), "submissions": names,
                      "sentence": assignment.sentence(code)}
                     for (qid, code), names in mistakes.items()),
                    key=lambda m: (-m["count"], m["question"], m["code"]))
    scores = sorted(totals.values())
    ordered = sorted(rows, key=lambda r: r.submission)
    return {
        "title": assignment.title, "rows": ordered, "totals": totals,
        "max_score": maximum, "bins": bins, "peak": max(bins + [1]),
        "per_question": per_question, "verdicts": VERDICT_ORDER, "mistakes": common,
        "review": [r for r in ordered if r.status == "needs-review"],
        "errors": [r for r in ordered if r.errors],  # whatever else they wait for
        "decided": [(r, lines) for r in ordered if (lines := decision_notes(r))],
        "notices": [(r, list(r.notices)) for r in ordered if r.notices],
        "unmatched": [f"{o.submission}, {o.question}" for o in unmatched],
        "renamed": list(renamed),
        "mean": statistics.fmean(scores) if scores else 0.0,
        "median": statistics.median(scores) if scores else 0.0,
    }
