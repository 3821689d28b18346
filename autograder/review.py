"""`graspgrade review`: a TA decides needs-review items and regrade requests of a batch.

The items come from the batch's own reports (``OUT/reports/<submission>.json``): every
question whose verdict is needs-review, or the questions a TA names for one submission.
Each decision is appended to ``OUT/overrides.toml`` with who made it, when, and the files it
was made on; then the submissions decided are graded again (the batch remembers its folder),
so report, gradebook and summary all show the decision.
"""

from __future__ import annotations

import getpass
import json
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from autograder.assignment import Assignment
from autograder.batch import ORIGIN, ROWS
from autograder.overrides import Override, append_override, override_from

ANSWER_WIDTH = 600  # characters of an answer's LaTeX shown in the terminal


class ReviewError(ValueError):
    """The folder is not a batch's output, or names no such submission or question."""


class StopReview(Exception):
    """The TA stops the walk; what is decided so far is kept."""


@dataclass(frozen=True)
class Item:
    """One question of one submission to decide, with the report's evidence."""

    submission: str
    student: str
    files: str  # the submission's files hash, recorded with the decision
    question: dict  # the question of the report's JSON
    report: Path  # the full HTML report, for a closer look

    @property
    def qid(self) -> str:
        return self.question["id"]


def batch_origin(out: Path) -> dict:
    """The folder and assignment the last ``batch --out OUT`` graded, as it recorded them."""
    try:
        origin = json.loads((out / "state" / ORIGIN).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise ReviewError(f"{out} holds no batch output (no state/batch.json): run "
                          f"`graspgrade batch FOLDER --out {out}` first") from None
    if not isinstance(origin, dict) or not isinstance(origin.get("folder"), str):
        raise ReviewError(f"{out}/state/batch.json is damaged: run the batch again")
    return origin


def items(out: Path, submission: str | None = None, questions: tuple[str, ...] = ()
          ) -> list[Item]:
    """The needs-review questions of every submission (or of ``submission``), and the
    ``questions`` named for ``submission`` whatever their verdict."""
    if questions and submission is None:
        raise ReviewError("--question needs --submission: name whose question to review")
    found = []
    states = sorted((out / "state" / ROWS).glob("*.json"))
    rows = []
    for path in states:
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(row, dict) and "submission" in row and "questions" in row:
            rows.append(row)
    if submission is not None:
        rows = [r for r in rows if submission in (r["submission"], r.get("student"))]
        if not rows:
            raise ReviewError(f"no submission {submission!r} in {out} (the gradebook's "
                              "submission column names them)")
    for row in rows:
        report_json = out / "reports" / f"{row['submission']}.json"
        report = _questions(report_json)
        if report is None:
            if submission is None:
                continue
            raise ReviewError(f"the report of {row['submission']} ({report_json}) is missing "
                              "or damaged: run the batch again (with --force if damaged)")
        known = [q["id"] for q in report]
        unknown = sorted(set(questions) - set(known))
        if unknown:
            raise ReviewError(f"no question {', '.join(unknown)} (questions: "
                              f"{', '.join(known)})")
        for q in report:
            if q["id"] in questions or (q["verdict"] == "needs-review" and not questions):
                found.append(Item(row["submission"], str(row.get("student", "")),
                                  str(row.get("files", "")), q,
                                  report_json.with_suffix(".html")))
    return found


def _questions(path: Path) -> list[dict] | None:
    """The questions of a report's JSON, each with every field the review shows (absent
    ones empty), or None when the file is missing or not such a report."""
    try:
        report = json.loads(path.read_text(encoding="utf-8"))
        questions = report["questions"]
        shown = []
        for q in questions:
            if not (isinstance(q["id"], str) and isinstance(q["verdict"], str)):
                return None
            source = q.get("source") if isinstance(q.get("source"), dict) else {}
            step = q.get("first_wrong_step") if isinstance(q.get("first_wrong_step"),
                                                           dict) else None
            override = q.get("override") if isinstance(q.get("override"), dict) else None
            shown.append({
                "id": q["id"], "verdict": q["verdict"], "title": str(q.get("title", "")),
                "score": float(q.get("score", 0)), "max_score": float(q["max_score"]),
                "feedback": str(q.get("feedback", "")), "answer": str(q.get("answer") or ""),
                "expected": str(q.get("expected") or ""),
                "source": {k: source.get(k) for k in ("file", "name", "cell")},
                "first_wrong_step": step and {"name": str(step.get("name", "")),
                                              "got": list(step.get("got") or []),
                                              "expected": list(step.get("expected") or [])},
                "override": override and {"stale": bool(override.get("stale")),
                                          "graded": override.get("graded") or {}},
            })
        return shown
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return None


def decision(item: Item, assignment: Assignment, verdict: str | None, score: float | None,
             comment: str, by: str | None) -> Override:
    """The override that records a decision about ``item``, checked as overrides.toml's
    entries are, with who made it, when, and on which files."""
    table = {"submission": item.submission, "question": item.qid, "comment": comment,
             "by": by or _who(), "at": datetime.now(timezone.utc).isoformat("T", "seconds"),
             "files": item.files}
    table.update({k: v for k, v in (("verdict", verdict), ("score", score)) if v is not None})
    return override_from(table, assignment, "the decision")


def _who() -> str:
    try:
        return getpass.getuser()
    except (OSError, KeyError):
        return "ta"


Ask = Callable[[Item], tuple[str | None, float | None, str] | None]
"""Asks the TA about an item: (verdict, score, comment), None to skip; raises
:class:`StopReview` to stop."""


def walk(out: Path, found: list[Item], assignment: Assignment, ask: Ask, by: str | None
         ) -> list[Override]:
    """Ask about each item in turn and record each decision at once (so stopping midway
    keeps what was decided)."""
    made = []
    for item in found:
        try:
            answer = ask(item)
        except StopReview:
            break
        if answer is None:
            continue
        verdict, score, comment = answer
        override = decision(item, assignment, verdict, score, comment, by)
        append_override(out, override, assignment)
        made.append(override)
    return made


def ask_in_terminal(item: Item, *, color: bool) -> tuple[str, float | None, str] | None:
    """Show ``item`` and ask for a decision: correct, partial (with its points), incorrect,
    skip, or quit (which stops the walk, keeping what was decided)."""
    import click

    from autograder.render import render

    click.echo(render("review/item.txt.j2", item=item, width=ANSWER_WIDTH, color=color),
               nl=False)
    points = item.question["max_score"]
    try:
        choice = click.prompt("  decide: [c]orrect, [p]artial, [i]ncorrect, [s]kip, [q]uit",
                              type=click.Choice(["c", "p", "i", "s", "q"]), show_choices=False)
        if choice == "q":
            raise StopReview
        if choice == "s":
            return None
        score = None
        if choice == "p":
            score = click.prompt(f"  points (0-{points:g})", type=click.FloatRange(0, points))
        comment = click.prompt("  comment for the student (Enter for none)", default="",
                               show_default=False)
    except click.Abort:  # Ctrl-C or the end of input
        raise StopReview from None
    verdict = {"c": "correct", "p": "partial", "i": "incorrect"}[choice]
    return verdict, score, comment
