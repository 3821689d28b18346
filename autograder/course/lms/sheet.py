"""A per-student sheet for spreadsheets.  Unlike the batch's ``gradebook.csv`` (one row per
submission, as graded) it has a row for each student of a group and every identifier known
of them, the raw total beside the late penalty, and which questions a TA overrode, for any
LMS or registrar import done by hand.
"""

from __future__ import annotations

from typing import Any

from autograder.course.lms.grades import (
    ID_LABELS,
    ID_ORDER,
    Export,
    Gradebook,
    QuestionScore,
    count,
    one_line,
)
from autograder.report.safetext import csv_text

# ----------------------------------------------------------------------------- plain CSV

def plain_csv(book: Gradebook) -> Export:
    """Every submission, final grade and identifiers: submission, student, name, one column
    per kind of id known (canvas_id, sid, email, ...), total, raw_total, penalty, max, late,
    status, a score and a verdict per question, the questions a TA overrode, and the
    batch's warnings."""
    kinds = {key for row in book.rows for key in row.ids}
    id_keys = [k for k in ID_ORDER if k in kinds] + sorted(kinds - set(ID_ORDER))
    qids = [qid for qid, _, _ in book.questions]
    table: list[list[Any]] = [[
        "submission", "student", "name", *(ID_LABELS.get(k, k) for k in id_keys), "total",
        "raw_total", "penalty", "max", "late", "status",
        *(f"{qid} {kind}" for qid in qids for kind in ("score", "verdict")), "overridden",
        "warnings"]]
    for row in book.rows:
        cells: list[Any] = []
        for qid in qids:
            q = row.questions.get(qid, QuestionScore(0.0, "missing"))
            cells += [q.score, q.verdict]
        overridden = " ".join(qid for qid, q in row.questions.items() if q.overridden)
        table.append([row.submission, one_line(row.student), one_line(row.name),
                      *(row.ids.get(k, "") for k in id_keys), row.total, row.raw_total,
                      row.penalty, row.max, "yes" if row.late else "no", row.status, *cells,
                      overridden, "; ".join(one_line(w) for w in row.warnings)])
    waiting = sum(r.undecided for r in book.rows)
    notes = ((f"{count(waiting, 'submission')} still needing review: totals provisional",)
             if waiting else ())
    return Export(csv_text(table), len(book.rows), notes)
