"""`graspgrade review`: a TA decides needs-review items and regrade requests of a batch.

The items come from the batch's own records (``OUT/reports/<submission>.json`` and its
saved rows): every question whose verdict is needs-review or whose decision went stale, every
late penalty the late policy could not work out, or the questions a TA names for one
submission.
Each decision is appended to ``OUT/overrides.toml`` with who made it, when, and the files it
was made on; then the submissions decided are graded again (the batch remembers its folder),
so report, gradebook and summary all show the decision.
"""

from __future__ import annotations

import difflib
import functools
import getpass
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from autograder.authoring.assignment import Assignment
from autograder.course.batch import ORIGIN, ROWS, VALUES, LastRun, last_run
from autograder.course.overrides import (
    MAX_TEXT,
    Override,
    OverrideError,
    append_override,
    override_from,
)
from autograder.report.safetext import one_line

ANSWER_WIDTH = 300  # characters of the LaTeX shown of an older report, which has no values
MAX_WRITTEN = 20_000  # characters of a written answer shown in the terminal


class ReviewError(ValueError):
    """The folder is not a batch's output, or names no such submission or question."""


class StopReview(Exception):
    """The TA stops the walk; what is decided so far is kept."""


@dataclass(frozen=True)
class Item:
    """One thing of one submission to decide, with the report's evidence: a question (from
    the report's JSON), or its late penalty (``question`` None)."""

    submission: str
    student: str
    files: str  # the submission's files hash, recorded with the decision
    question: dict | None
    report: Path  # the full HTML report, for a closer look
    notices: tuple[str, ...] = ()  # what the batch said of the submission (its lateness)
    values: Path | None = None  # the report's values (state/values/), to show in 2-D

    @property
    def what(self) -> str:
        return self.question["id"] if self.question else "late penalty"


def batch_origin(out: Path) -> LastRun:
    """The folder and assignment the last ``batch --out OUT`` graded, as it recorded them."""
    origin = last_run(out)
    if origin is None:
        raise ReviewError(f"{out} holds no batch output (no readable state/{ORIGIN}): run "
                          f"`graspgrade batch FOLDER --out {out}` first")
    return origin


def items(out: Path, submission: str | None = None, questions: tuple[str, ...] = (), *,
          late: bool = False) -> list[Item]:
    """What waits for a person in every submission (or in ``submission``): needs-review
    questions, stale decisions, late penalties to decide; or the ``questions`` named for
    ``submission`` whatever their verdict; or (``late``) its late penalty, whatever it is."""
    if questions and submission is None:
        raise ReviewError("--question needs --submission: name whose question to review")
    rows = _rows(out)
    if submission is not None:
        rows = [r for r in rows if submission in (r["submission"], r.get("student"))]
        if not rows:
            raise ReviewError(f"no submission {submission!r} in {out}{_close(submission, out)}"
                              " (the gradebook's submission column names them)")
    found = []
    for row in rows:
        report_json = out / "reports" / f"{row['submission']}.json"
        report = _questions(report_json)
        if report is None:
            if submission is None:
                continue
            raise ReviewError(f"the report of {row['submission']} ({report_json}) is missing "
                              "or damaged: run the batch again (with --force if damaged)")
        named = _named(questions, [q["id"] for q in report])
        here = functools.partial(Item, row["submission"], str(row.get("student", "")),
                                 str(row.get("files", "")), report=report_json.with_suffix(
                                     ".html"), notices=tuple(map(str, row.get("notices", []))),
                                 values=out / "state" / VALUES / f"{row['submission']}.json")
        if late:
            found.append(here(None))
            continue
        for q in report:
            stale = bool(q["override"] and q["override"]["stale"])
            if q["id"] in named or (not questions and (q["verdict"] == "needs-review" or stale)):
                found.append(here(q))
        if not questions and ("penalty" in row and row["penalty"] is None
                              or "late penalty" in row.get("stale", [])):
            found.append(here(None))
    return found


def _rows(out: Path) -> list[dict]:
    """The batch's saved rows of the submissions now in its gradebook."""
    try:
        current = {r["submission"] for r in json.loads(
            (out / "grades.json").read_text(encoding="utf-8"))["rows"]}
    except (OSError, ValueError, TypeError, KeyError):
        current = None
    rows = []
    for path in sorted((out / "state" / ROWS).glob("*.json")):
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(row, dict) and isinstance(row.get("submission"), str) \
                and (current is None or row["submission"] in current):
            rows.append(row)
    return rows


def _close(submission: str, out: Path) -> str:
    """", did you mean ...?" for a submission named almost as one of the batch's."""
    known = [r["submission"] for r in _rows(out)]
    near = [k for k in known if k.startswith(submission)] or \
        difflib.get_close_matches(submission, known, n=3)
    return f"; did you mean {' or '.join(map(one_line, near[:3]))}?" if near else ""


def _named(questions: tuple[str, ...], known: list[str]) -> set[str]:
    """The question ids ``questions`` name, in any case."""
    by_case = {k.lower(): k for k in known}
    unknown = [q for q in questions if q.lower() not in by_case]
    if unknown:
        raise ReviewError(f"no question {', '.join(unknown)} (questions: {', '.join(known)})")
    return {by_case[q.lower()] for q in questions}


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
                "written": str(q.get("written") or "")[:MAX_WRITTEN],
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


def decision(item: Item, assignment: Assignment, decided: dict, by: str | None) -> Override:
    """The override that records ``decided`` (verdict, score, penalty, comment: as an
    overrides.toml entry has them) about ``item``, checked as the file's entries are, with
    who made it, when, and on which files."""
    table = {"submission": item.submission, "by": by or _who(),
             "at": datetime.now(timezone.utc).isoformat("T", "seconds"), "files": item.files}
    if item.question is not None:
        table["question"] = item.question["id"]
    table.update({k: v for k, v in decided.items() if v is not None})
    return override_from(table, assignment, "the decision")


def _who() -> str:
    try:
        return getpass.getuser()
    except (OSError, KeyError):
        return "ta"


Ask = Callable[[Item], dict | None]
"""Asks the TA about an item: the decision's fields, None to skip; raises
:class:`StopReview` to stop."""


def walk(out: Path, found: list[Item], assignment: Assignment, ask: Ask, by: str | None,
         tell: Callable[[str], None] = lambda line: None
         ) -> tuple[list[Override], OverrideError | None]:
    """Ask about each item in turn and record each decision at once (so stopping midway
    keeps what was decided); ``tell`` hears what was recorded.  Returns the decisions
    recorded, and the error that stopped the walk (a decision that is not valid, or an
    overrides.toml broken meanwhile), if one did."""
    made: list[Override] = []
    for item in found:
        try:
            decided = ask(item)
        except StopReview:
            break
        if decided is None:
            continue
        try:
            override = decision(item, assignment, decided, by)
            append_override(out, override, assignment)
        except OverrideError as exc:
            return made, exc
        made.append(override)
        tell(f"  recorded: {one_line(item.submission)} {item.what}: " + (
            f"{override.penalty:g} points taken" if override.penalty is not None
            else f"{override.verdict}, {override.score:g} points"))
    return made, None


def ask_in_terminal(item: Item, *, color: bool, max_score: float) -> dict | None:
    """Show ``item`` and ask for a decision: for a question correct, partial (with its
    points), incorrect; for a late penalty the points to take; or skip, or quit (which
    stops the walk, keeping what was decided)."""
    import click

    # (here, not at the top: render imports sympy, which `graspgrade review` needs only
    # once it shows an item)
    from autograder.report.render import render

    click.echo(render("review/item.txt.j2", item=item,
                      values=_values(item) if item.question else [], width=ANSWER_WIDTH,
                      color=color), nl=False)
    try:
        if item.question is None:
            penalty = _points(f"  points to take for lateness (0-{max_score:g}), [s]kip, "
                              "[q]uit", 0, max_score, words=("s", "q"))
            if penalty == "q":
                raise StopReview
            return None if penalty == "s" else {"penalty": penalty, "comment": _comment()}
        points = item.question["max_score"]
        choice = click.prompt("  decide: [c]orrect, [p]artial, [i]ncorrect, [s]kip, [q]uit",
                              type=click.Choice(["c", "p", "i", "s", "q"]), show_choices=False)
        if choice == "q":
            raise StopReview
        if choice == "s":
            return None
        score = _points(f"  points (strictly between 0 and {points:g})", 0, points,
                        strictly=True) if choice == "p" else None
        verdict = {"c": "correct", "p": "partial", "i": "incorrect"}[choice]
        return {"verdict": verdict, "score": score, "comment": _comment()}
    except click.Abort:  # Ctrl-C or the end of input
        raise StopReview from None


def _values(item: Item) -> list[dict]:
    """The answer and expected value of each part of ``item``'s question, read back from the
    batch's value trees (as the grader reads a submission's: whitelisted nodes, bounded), to
    be printed in 2-D as the text report prints them; [] where the batch kept none (one of an
    older graspgrade: then the report's LaTeX is shown)."""
    from autograder.sandbox.inside import codec

    def read(tree: object) -> object:
        try:
            return None if tree is None else codec.decode(tree)
        except codec.CodecError as exc:
            return f"(not shown: {exc})"

    try:
        parts = json.loads(item.values.read_text(encoding="utf-8"))[item.question["id"]]
        return [{"part": str(v["part"]), "answer": read(v["answer"]),
                 "expected": read(v["expected"])} for v in parts]
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return []


def _points(prompt: str, low: float, high: float, *, strictly: bool = False,
            words: tuple[str, ...] = ()) -> float | str:
    """A number in ``low..high`` (exclusive when ``strictly``), or one of ``words``, asked
    until one is given."""
    import click

    while True:
        answer = click.prompt(prompt).strip().lower()
        if answer in words:
            return answer
        try:
            value = float(answer)
        except ValueError:
            value = math.nan
        inside = low < value < high if strictly else low <= value <= high
        if inside:  # (never for nan)
            return value
        alternatives = f", {', '.join(words[:-1])} or {words[-1]}" if words else ""
        click.echo(f"  a number strictly between {low:g} and {high:g}" if strictly else
                   f"  a number from {low:g} to {high:g}{alternatives}")


def _comment() -> str:
    import click

    while True:
        comment = click.prompt("  comment for the student (Enter for none)", default="",
                               show_default=False)
        if len(comment) <= MAX_TEXT:
            return comment
        click.echo(f"  at most {MAX_TEXT} characters, please (that was {len(comment)})")
