"""A TA's decisions about single questions, kept as data beside a batch: ``OUT/overrides.toml``.

A needs-review verdict, a regrade request or a judgement call is decided by a person, once,
and every later batch (``--force`` or not) applies the decision to the reports, the
gradebook and the summary.  The file is plain TOML that a TA may edit by hand; ``graspgrade
review`` appends to it.  Each decision is an ``[[override]]`` table::

    [[override]]
    submission = "doejohn_22222"       # the gradebook's submission (or student) column
    question = "Q3"
    verdict = "correct"                # optional when score is given
    score = 20                         # optional: all the question's points for "correct"
    comment = "sign convention accepted"
    by = "ta"                          # who and when: filled in by `review`
    at = "2026-12-13T14:02:00+00:00"
    files = "9f2c…"                    # the submission's files when it was decided

A late penalty the policy cannot work out (a Canvas late flag, with a penalty per day) is
decided the same way, with ``penalty`` (points taken from the total) and no question.

A decision holds only while the submission's files are the ones it was made on: ``review``
records them (``files``), and an entry written by hand is pinned to the files the first
batch after its last edit sees.  When a student's files change later, the decision is shown
as stale and not applied, so that nobody's new work is graded by an old judgement.  The
last entry for a submission's question wins.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from autograder.authoring.assignment import Assignment
from autograder.storage import write_atomically

FILE = "overrides.toml"
VERDICTS = ("correct", "partial", "incorrect")
KEYS = ("submission", "question", "verdict", "score", "penalty", "comment", "by", "at",
        "files")
NUMBERS = ("score", "penalty")
LATE = "[late]"
"""The key of a submission's late-penalty decision among its question ids."""
MAX_TEXT = 2000  # characters of a comment (a decision is a sentence, not an essay)


class OverrideError(ValueError):
    """overrides.toml cannot be read, or one of its entries is not a valid decision."""


@dataclass(frozen=True)
class Override:
    """One decision: the question's new verdict and points, and who decided it, when, why."""

    submission: str
    question: str  # "" for a late-penalty decision
    verdict: str
    score: float
    comment: str = ""
    by: str = ""
    at: str = ""
    files: str = ""  # the submission's files hash it was made on ("" until pinned)
    penalty: float | None = None  # a late-penalty decision: the points taken

    @property
    def key(self) -> str:
        """What a hand-made entry is pinned by: its decision, not who or when."""
        text = json.dumps([self.submission, self.question, self.verdict, self.score,
                           self.comment, self.penalty])
        return hashlib.sha256(text.encode()).hexdigest()[:24]

    @property
    def about(self) -> str:
        """The question it decides, or :data:`LATE`."""
        return self.question or LATE


def signed(by: str, at: str) -> str:
    """Who made a decision and on which day, for staff: "tara 2026-12-13"."""
    return " ".join(x for x in (by or "course staff", at[:10]) if x)


@dataclass(frozen=True)
class Decision:
    """An override as it stands for one graded submission."""

    override: Override
    stale: bool  # the submission's files changed since: shown, not applied


# ----------------------------------------------------------------------------- reading

def load_overrides(out: Path, assignment: Assignment) -> list[Override]:
    """The decisions in ``out/overrides.toml`` (none when there is no file), validated."""
    path = out / FILE
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError) as exc:
        raise OverrideError(f"cannot read {path}: {exc}") from None
    return parse_overrides(text, assignment, str(path))


def parse_overrides(text: str, assignment: Assignment, where: str = FILE) -> list[Override]:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise OverrideError(f"{where} is not valid TOML: {exc}") from None
    extra = sorted(set(data) - {"override"})
    if extra:
        raise OverrideError(f"{where}: only [[override]] tables belong here, not "
                            f"{', '.join(extra)}")
    tables = data.get("override", [])
    if not isinstance(tables, list):
        raise OverrideError(f"{where}: write each decision as an [[override]] table")
    return [override_from(t, assignment, f"{where}, override {i + 1}")
            for i, t in enumerate(tables)]


def override_from(table: dict[str, Any], assignment: Assignment, here: str) -> Override:
    """The decision an ``[[override]]`` table (as a dict) describes, checked: an omitted
    score is all the points for correct and none for incorrect; an omitted verdict follows
    from the score; and the two agree (partial is strictly between none and all)."""

    def fail(why: str) -> OverrideError:
        return OverrideError(f"{here}: {why}")

    unknown = sorted(set(table) - set(KEYS))
    if unknown:
        raise fail(f"unknown key {', '.join(map(repr, unknown))} (it takes {', '.join(KEYS)})")
    for key in KEYS:
        if key in table and key not in NUMBERS and not isinstance(table[key], str):
            raise fail(f"{key} must be a string, not {table[key]!r}")
        if isinstance(table.get(key), str) and len(table[key]) > MAX_TEXT:
            raise fail(f"{key} is longer than {MAX_TEXT} characters")
        value = table.get(key)
        if key in NUMBERS and value is not None and (
                isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise fail(f"{key} must be a number, not {value!r}")
    if not table.get("submission", "").strip():
        raise fail("'submission' is missing")
    if table.get("at"):
        try:
            datetime.fromisoformat(table["at"])
        except ValueError:
            raise fail(f"at {table['at']!r} is not a date and time, such as "
                       "2026-12-13T14:02:00+00:00") from None
    if "penalty" in table:
        return _penalty(table, assignment, fail)
    if not table.get("question", "").strip():
        raise fail("'question' is missing (or 'penalty', for a late penalty)")
    ids = [q.id for q in assignment.questions]
    if table["question"] not in ids:
        raise fail(f"question {table['question']!r} is not one of {', '.join(ids)}")
    points = assignment.question(table["question"]).points
    here = f"{here} ({table['submission']}, {table['question']})"
    verdict, score = table.get("verdict"), table.get("score")
    if verdict is not None and verdict not in VERDICTS:
        raise fail(f"verdict {verdict!r} is not one of {', '.join(VERDICTS)}")
    if score is not None:
        if not 0 <= score <= points:
            raise fail(f"score {score:g} is outside 0..{points:g}, the question's points")
    if verdict is None and score is None:
        raise fail("give a verdict, a score, or both")
    if score is None:
        if verdict == "partial":
            raise fail("a partial verdict needs its score")
        score = points if verdict == "correct" else 0.0
    if verdict is None:
        verdict = "correct" if score == points else "incorrect" if score == 0 else "partial"
    agrees = {"correct": score == points, "incorrect": score == 0,
              "partial": 0 < score < points}[verdict]
    if not agrees:
        raise fail(f"{'an' if verdict[0] in 'aeiou' else 'a'} {verdict} verdict with "
                   f"{score:g} of {points:g} points contradicts itself: give the verdict or "
                   "the score alone, or ones that agree")
    return Override(table["submission"], table["question"], verdict, float(score),
                    table.get("comment", ""), table.get("by", ""), table.get("at", ""),
                    table.get("files", ""))


# ----------------------------------------------------------------------------- writing

def _penalty(table: dict[str, Any], assignment: Assignment, fail) -> Override:
    """A late-penalty decision: the points taken from the submission's total."""
    extra = sorted({"question", "verdict", "score"} & set(table))
    if extra:
        raise fail(f"a late-penalty decision ('penalty') takes no {', '.join(extra)}: "
                   "decide a question in an entry of its own")
    penalty = table["penalty"]
    if not 0 <= penalty <= assignment.max_score:
        raise fail(f"penalty {penalty:g} is outside 0..{assignment.max_score:g}, the "
                   "assignment's points")
    return Override(table["submission"], "", "", 0.0, table.get("comment", ""),
                    table.get("by", ""), table.get("at", ""), table.get("files", ""),
                    float(penalty))


def _toml_string(text: str) -> str:
    """``text`` as a TOML basic string (control characters escaped, no lone surrogates)."""
    out = []
    for char in text.encode("utf-8", "replace").decode("utf-8"):
        if char in '"\\':
            out.append("\\" + char)
        elif char in "\b\t\n\f\r":
            out.append({"\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}[char])
        elif ord(char) < 0x20 or ord(char) == 0x7F:
            out.append(f"\\u{ord(char):04x}")
        else:
            out.append(char)
    return '"' + "".join(out) + '"'


def override_toml(override: Override) -> str:
    """One ``[[override]]`` table, as ``review`` appends it."""
    lines = ["[[override]]"]
    for key in KEYS:
        value = getattr(override, key)
        if key in NUMBERS:
            if (key == "penalty") == (override.penalty is not None):
                lines.append(f"{key} = {value:g}")
        elif value:
            lines.append(f"{key} = {_toml_string(value)}")
    return "\n".join(lines) + "\n"


def append_override(out: Path, override: Override, assignment: Assignment) -> None:
    """Add ``override`` at the end of ``out/overrides.toml``, keeping what is there (a TA's
    own comments too); the whole file is checked before it replaces the old one."""
    path = out / FILE
    try:
        before = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        before = ("# Decisions by course staff; `graspgrade review` adds to this file and every "
                  "`graspgrade batch` applies it.\n")
    text = before + ("" if before.endswith("\n") or not before else "\n") + "\n" + \
        override_toml(override)
    parse_overrides(text, assignment, str(path))
    write_atomically(path, text)


# ----------------------------------------------------------------------------- deciding

def owners(overrides: list[Override], submissions: dict[str, tuple[tuple[str, ...], str]],
           pins: dict[str, str]) -> tuple[dict[str, list[Override]], list[Override]]:
    """Which submission each decision is about, and the decisions about none.

    ``submissions`` maps each id to the names a decision may call it by (its id, the id it
    had before a new entry took it, its LMS student) and its files' hash.  Of the
    submissions a decision names, it belongs to the one with the files it was made on (so a
    decision follows a submission that was renamed), else to the one it names by id."""
    owned: dict[str, list[Override]] = {sid: [] for sid in submissions}
    lost = []
    for override in overrides:
        named = [sid for sid, (names, _) in submissions.items() if override.submission in names]
        made_on = override.files or pins.get(override.key)
        pick = ([sid for sid in named if made_on and submissions[sid][1] == made_on]
                or [sid for sid in named if sid == override.submission] or named)
        if pick:
            owned[pick[0]].append(override)
        else:
            lost.append(override)
    return owned, lost


def decisions(overrides: list[Override], files: str, pins: dict[str, str]
              ) -> dict[str, Decision]:
    """The decisions about one submission, whose files hash to ``files``, per question
    (the last entry for a question wins); ``pins`` maps a hand-written entry's key to the
    files it was first seen with, and gains the new ones."""
    found: dict[str, Decision] = {}
    for override in overrides:
        made_on = override.files or pins.setdefault(override.key, files)
        found[override.about] = Decision(override, stale=made_on != files)
    return found
