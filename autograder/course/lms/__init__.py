"""Grade exports an LMS imports as they are, made from a batch's ``grades.json``.

``graspgrade batch FOLDER --out OUT`` leaves ``OUT/grades.json``: the class's final grades
(TA overrides and late penalties applied), one row per student of each submission, with
what is known of the student (a Canvas user id, a student id, an email).  This module reads
that file and nothing else, and writes one of three CSV files from it:

- ``canvas``: Canvas's gradebook import file.  The header is ``Student, ID, SIS User ID, SIS
  Login ID, Section`` and one assignment column; Canvas matches each row to a student by
  ``ID`` (the Canvas user id), else by SIS User ID or SIS Login ID, and the column to an
  assignment by ``Name (id)``, creating a new assignment for a column it cannot match.  The
  score is the final total.  A ``    Points Possible`` row (as in Canvas's own exports) is
  written only when the column is a new assignment: Canvas's importer reads that row as the
  assignment's points, and for an existing assignment it would change them.
- ``gradescope``: one row per student, ``Name, SID, Email, Score``: keyed by email where it
  is known, else by student id, the two identifiers Gradescope's roster and exports use.
- ``csv``: a per-student sheet for spreadsheets.  Unlike the batch's ``gradebook.csv`` (one
  row per submission, as graded) it has a row for each student of a group and every
  identifier known of them, the raw total beside the late penalty, and which questions a TA
  overrode, for any LMS or registrar import done by hand.

A roster (a Canvas gradebook export, or a Gradescope roster download) fills in what
grades.json does not know: Canvas's names, SIS ids and sections, or a Gradescope email or
SID found by name.

Nothing is guessed.  A row that cannot be matched to a student, two rows that claim the same
student, and a grade still waiting for review are left out of an LMS file, each with a note
(the command prints the notes on stderr), so a TA never imports a grade to the wrong student,
a provisional one, or loses one unawares.  Every file is written by
:func:`autograder.report.safetext.csv_text`, so no name, id or title can become a formula.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from autograder.report.safetext import csv_text

FORMAT = 1
TARGETS = ("canvas", "gradescope", "csv")

CANVAS_HEADER = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
POINTS_POSSIBLE = "    Points Possible"
"""The first cell of the row of Canvas's export that gives each assignment's points
(Canvas's importer finds it by the words ``Points Possible`` in the first cell)."""
CANVAS_TEST_STUDENT = "Student, Test"
"""The student Canvas adds to every course for its Student View; never a real student."""
CANVAS_ASSIGNMENT = re.compile(r"\(\d+\)\s*$")
DIGITS = re.compile(r"[0-9]+")

GRADESCOPE_HEADER = ("Name", "SID", "Email", "Score")

ID_ORDER = ("canvas", "sid", "email")
ID_LABELS = {"canvas": "canvas_id"}


class ExportError(ValueError):
    """grades.json or a roster cannot be read; the message says which and why, in one line."""


# ----------------------------------------------------------------------------- grades.json

@dataclass(frozen=True)
class QuestionScore:
    score: float
    verdict: str
    overridden: bool = False

    @property
    def undecided(self) -> bool:
        """Still waiting for a person: needs review, and no TA has overridden it."""
        return self.verdict == "needs-review" and not self.overridden


@dataclass(frozen=True)
class GradeRow:
    """One submission's final grade, and who it belongs to as far as the batch knows."""

    submission: str
    student: str
    name: str
    ids: dict[str, str]
    total: float
    raw_total: float
    max: float
    status: str
    late: bool
    penalty: float
    questions: dict[str, QuestionScore] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    pending: tuple[str, ...] = ()  # what else a person must decide (a late penalty...)

    @property
    def undecided(self) -> bool:
        """Its total is provisional: a question still needs review (or the row says so and
        gives no questions to tell which), or something else waits for a person."""
        if any(q.undecided for q in self.questions.values()) or self.pending:
            return True
        return self.status == "needs-review" and not self.questions


@dataclass(frozen=True)
class Gradebook:
    assignment: str
    max_score: float
    questions: tuple[tuple[str, str, float], ...]  # (id, title, points)
    rows: tuple[GradeRow, ...]


@dataclass(frozen=True)
class Export:
    """A file to write, how many students it grades, and what the TA must be told."""

    text: str
    students: int
    notes: tuple[str, ...] = ()


_REQUIRED = object()


def _get(obj: dict, key: str, kind: type, where: str, default: Any = _REQUIRED) -> Any:
    """``obj[key]``, checked to be of ``kind`` (``float``: any finite number, not a bool)."""
    value = obj.get(key)
    if value is None:
        value = default
    if value is _REQUIRED:
        raise ExportError(f"grades.json: {where} has no {key!r}")
    if kind is float:
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise ExportError(f"grades.json: {where}.{key} is not a number")
        return float(value)
    if not isinstance(value, kind):
        raise ExportError(f"grades.json: {where}.{key} is not {_KINDS[kind]}")
    return value


_KINDS = {str: "text", bool: "true or false", dict: "an object", list: "a list"}


def _ids(raw: dict, where: str) -> dict[str, str]:
    ids = {}
    for key, value in _get(raw, "ids", dict, where, {}).items():
        if isinstance(value, bool) or not isinstance(value, (str, int)):
            raise ExportError(f"grades.json: {where}.ids.{key} is not text")
        if str(value).strip():
            ids[str(key)] = str(value).strip()
    return ids


def _questions(raw: dict, where: str) -> dict[str, QuestionScore]:
    found = {}
    for qid, q in _get(raw, "questions", dict, where, {}).items():
        at = f"{where}.questions.{qid}"
        if not isinstance(q, dict):
            raise ExportError(f"grades.json: {at} is not an object")
        found[str(qid)] = QuestionScore(_get(q, "score", float, at),
                                        _get(q, "verdict", str, at, ""),
                                        _get(q, "overridden", bool, at, False))
    return found


def _row(raw: Any, index: int, max_score: float) -> GradeRow:
    where = f"rows[{index}]"
    if not isinstance(raw, dict):
        raise ExportError(f"grades.json: {where} is not an object")
    submission = _get(raw, "submission", str, where)
    total = _get(raw, "total", float, where)
    warnings = _get(raw, "warnings", list, where, [])
    return GradeRow(
        submission=submission,
        student=_get(raw, "student", str, where, submission),
        name=_get(raw, "name", str, where, ""),
        ids=_ids(raw, where),
        total=total,
        raw_total=_get(raw, "raw_total", float, where, total),
        max=_get(raw, "max", float, where, max_score),
        status=_get(raw, "status", str, where, "graded"),
        late=_get(raw, "late", bool, where, False),
        penalty=_get(raw, "penalty", float, where, 0.0),
        questions=_questions(raw, where),
        warnings=tuple(str(w) for w in warnings),
        pending=tuple(str(w) for w in _get(raw, "pending", list, where, [])),
    )


def parse_grades(data: Any) -> Gradebook:
    """The gradebook in ``data`` (grades.json, decoded), checked field by field."""
    if not isinstance(data, dict):
        raise ExportError("grades.json is not a JSON object")
    version = data.get("format")
    if version != FORMAT:
        raise ExportError(f"grades.json is format {version!r}; this graspgrade reads format "
                          f"{FORMAT}: rerun `graspgrade batch` with this version")
    max_score = _get(data, "max_score", float, "the file")
    questions = []
    for index, q in enumerate(_get(data, "questions", list, "the file", [])):
        where = f"questions[{index}]"
        if not isinstance(q, dict):
            raise ExportError(f"grades.json: {where} is not an object")
        questions.append((_get(q, "id", str, where), _get(q, "title", str, where, ""),
                          _get(q, "points", float, where, 0.0)))
    rows = _get(data, "rows", list, "the file")
    return Gradebook(_get(data, "assignment", str, "the file", ""), max_score,
                     tuple(questions), tuple(_row(r, i, max_score) for i, r in enumerate(rows)))


def load_grades(out: Path) -> Gradebook:
    """The gradebook a batch wrote into the folder ``out``."""
    path = out / "grades.json"
    if not path.is_file():
        raise ExportError(f"{out} has no grades.json: run `graspgrade batch FOLDER --out {out}`"
                          " first")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ExportError(f"{path} is not UTF-8 text: rerun `graspgrade batch`") from None
    except json.JSONDecodeError as exc:
        raise ExportError(f"{path} is not valid JSON (line {exc.lineno}, column {exc.colno}):"
                          " rerun `graspgrade batch`") from None
    return parse_grades(data)


# ----------------------------------------------------------------------------- rosters

def _read_table(path: Path, what: str) -> tuple[list[str], list[list[str]]]:
    """A CSV file's header and rows (a byte-order mark and ``;`` separators allowed, as
    spreadsheets and some Canvas locales write them)."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ExportError(f"cannot read the roster {path}: {exc}") from None
    first = text.split("\n", 1)[0]
    delimiter = ";" if first.count(";") > first.count(",") else ","
    try:
        table = [[cell.strip() for cell in row]
                 for row in csv.reader(text.splitlines(), delimiter=delimiter)]
    except csv.Error as exc:
        raise ExportError(f"the roster {path} is not a CSV file: {exc}") from None
    if not table:
        raise ExportError(f"the roster {path} is empty; it should be {what}")
    return table[0], [row for row in table[1:] if any(row)]


def _column(header: list[str], *names: str) -> int | None:
    folded = [h.casefold() for h in header]
    for name in names:
        if name.casefold() in folded:
            return folded.index(name.casefold())
    return None


def _cell(row: list[str], index: int | None) -> str:
    return row[index] if index is not None and index < len(row) else ""


@dataclass(frozen=True)
class CanvasStudent:
    name: str
    id: str
    sis_user_id: str = ""
    sis_login_id: str = ""
    section: str = ""

    def cells(self) -> list[str]:
        return [self.name, self.id, self.sis_user_id, self.sis_login_id, self.section]


@dataclass(frozen=True)
class CanvasRoster:
    students: tuple[CanvasStudent, ...]
    points: dict[str, str]  # assignment column -> its Points Possible

    def by_id(self, canvas_id: str) -> CanvasStudent | None:
        return next((s for s in self.students if s.id == canvas_id), None)

    def by_sis(self, sis_id: str) -> CanvasStudent | None:
        return next((s for s in self.students if s.sis_user_id == sis_id), None)


def read_canvas_roster(path: Path) -> CanvasRoster:
    """A Canvas gradebook export: its students (not Canvas's test student) and the points
    its Points Possible row gives each assignment column."""
    header, rows = _read_table(path, "a Canvas gradebook export")
    where = [_column(header, name) for name in CANVAS_HEADER]
    if where[0] is None or where[1] is None:
        raise ExportError(f"the roster {path} has no Student and ID columns: is it a Canvas "
                          "gradebook export?")
    students, points = [], {}
    for row in rows:
        name, canvas_id = _cell(row, where[0]), _cell(row, where[1])
        if "Points Possible" in name:
            points = {h: _cell(row, i) for i, h in enumerate(header)}
        elif canvas_id and name != CANVAS_TEST_STUDENT:
            students.append(CanvasStudent(*(_cell(row, i) for i in where)))
    return CanvasRoster(tuple(students), points)


def _name_keys(*names: str) -> set[str]:
    """How a person's name may be written: as is, and ``Last, First`` turned around; case
    and spacing do not count."""
    keys = set()
    for name in names:
        plain = " ".join(name.casefold().split())
        if plain:
            keys.add(plain)
        if "," in plain:
            last, first = plain.split(",", 1)
            keys.add(" ".join(f"{first} {last}".split()))
    return keys


@dataclass(frozen=True)
class GradescopeStudent:
    name: str
    sid: str
    email: str

    @property
    def names(self) -> set[str]:
        return _name_keys(self.name)


def read_gradescope_roster(path: Path) -> tuple[GradescopeStudent, ...]:
    """A Gradescope roster download (``First Name, Last Name, SID, Email, Role, ...``, or a
    single ``Name`` column): its students."""
    header, rows = _read_table(path, "a Gradescope roster download")
    first, last = _column(header, "First Name"), _column(header, "Last Name")
    full = _column(header, "Name", "Full Name")
    sid, email = _column(header, "SID", "Student ID"), _column(header, "Email")
    role = _column(header, "Role")
    if sid is None and email is None:
        raise ExportError(f"the roster {path} has no SID or Email column: is it a Gradescope "
                          "roster download?")
    students = []
    for row in rows:
        if role is not None and _cell(row, role).casefold() not in ("", "student"):
            continue
        name = _cell(row, full) or " ".join(
            part for part in (_cell(row, first), _cell(row, last)) if part)
        students.append(GradescopeStudent(name, _cell(row, sid), _cell(row, email)))
    return tuple(students)


# ----------------------------------------------------------------------------- shared rules

def _count(n: int, thing: str) -> str:
    """``1 submission``, ``2 submissions``."""
    return f"{n} {thing}" + ("" if n == 1 else "s")


def _one_line(text: str) -> str:
    """A name on one line: a student's name never needs a newline or a run of spaces."""
    return " ".join(text.split())


def _decided(book: Gradebook, notes: list[str]) -> list[GradeRow]:
    """The rows whose grade is final; the rest are left out with a note, so that no
    provisional grade reaches students (a blank LMS cell keeps whatever is there)."""
    waiting = {r.submission: "; ".join(r.pending) or "needs review"
               for r in book.rows if r.undecided}
    if waiting:
        notes.append(f"left out {_count(len(waiting), 'submission')} still needing a "
                     "person: " + ", ".join(f"{s} ({why})" for s, why in waiting.items())
                     + "; decide review items with `graspgrade review OUT` (a late penalty "
                     "with the assignment's [late] policy), then export again")
    return [r for r in book.rows if not r.undecided]


def _unique(keyed: list[tuple[str, GradeRow, Any]], what: str,
            notes: list[str]) -> list[tuple[str, GradeRow, Any]]:
    """The ``(key, row, student)`` entries whose key no other entry has.  Two submissions
    claiming one student are both left out, with a note: which grade counts is the TA's
    call, not the exporter's."""
    counts = Counter(key.casefold() for key, _, _ in keyed)
    reported = set()
    for key, _, _ in keyed:
        folded = key.casefold()
        if counts[folded] > 1 and folded not in reported:
            reported.add(folded)
            clash = [r.submission for k, r, _ in keyed if k.casefold() == folded]
            notes.append(f"left out {', '.join(clash)}: all are {what} {key}; keep one in the "
                         "batch folder (or one grade) and export again")
    return [entry for entry in keyed if counts[entry[0].casefold()] == 1]


def _absent(names: list[str]) -> list[str]:
    """The note for roster students with no submission: left blank, not given 0, because a
    blank cell leaves the LMS grade as it is (an extension, an excused student, a grade
    entered by hand), while a 0 would overwrite it."""
    if not names:
        return []
    return [f"left out {_count(len(names), 'roster student')} with no submission (their LMS "
            f"grade stays as it is): {', '.join(names)}"]


def _late_note(rows: list[GradeRow]) -> list[str]:
    late = [r for r in rows if r.penalty > 0]
    if not late:
        return []
    return [f"{_count(len(late), 'late submission')}: the late penalty is already taken in "
            "these scores; if the LMS deducts for lateness itself, turn that off for this "
            "assignment or the penalty is taken twice"]


# ----------------------------------------------------------------------------- Canvas

def _canvas_student(row: GradeRow, roster: CanvasRoster | None,
                    notes: list[str]) -> CanvasStudent | None:
    """Who ``row`` is in Canvas: by its Canvas user id, else (with a roster) by its SIS id;
    ``None``, with a note, when Canvas could not tell."""
    canvas_id = row.ids.get("canvas", "")
    if canvas_id and not DIGITS.fullmatch(canvas_id):
        notes.append(f"{row.submission}: {canvas_id!r} is not a Canvas user id; ignored")
        canvas_id = ""
    sid = row.ids.get("sid", "")
    if roster is not None:
        found = (roster.by_id(canvas_id) if canvas_id else None) or (
            roster.by_sis(sid) if sid and not canvas_id else None)
        if found is not None:
            return found
        if canvas_id:
            notes.append(f"{row.submission} (Canvas user {canvas_id}) is not in the roster; "
                         "kept by its Canvas id (Canvas lists an id not in the course as an "
                         "unknown student)")
    if canvas_id:
        return CanvasStudent(_one_line(row.name or row.student), canvas_id)
    how = ("nor is its SIS id in the roster" if roster is not None and sid else
           "nor has it an SIS id to find in the roster" if roster is not None else
           "give --roster (a Canvas gradebook export) to match it by SIS id")
    notes.append(f"left out {row.submission}: no Canvas user id, so Canvas cannot match it; "
                 f"{how}")
    return None


def _canvas_name(student: CanvasStudent, notes: list[str]) -> list[str]:
    """The student's cells, the name blanked where Canvas would take the row for its
    Points Possible row (Canvas matches by ID, so the name is only shown)."""
    cells = student.cells()
    if "points possible" in cells[0].casefold():
        notes.append(f"Canvas user {student.id}: name blanked, as Canvas would read it as "
                     "the Points Possible row")
        cells[0] = ""
    return cells


def canvas_csv(book: Gradebook, column: str | None = None,
               roster: CanvasRoster | None = None) -> Export:
    """Canvas's gradebook import file: one row per student, the final total in ``column``
    (``Name (id)`` of an existing assignment), or in a new assignment named after the
    assignment's title when ``column`` is None.

    Roster students with no submission are omitted rather than given 0: a blank cell (or no
    row) leaves their Canvas grade as it is (an extension, an excused student, a grade
    entered by hand), while a 0 would overwrite it; they are named in a note instead."""
    notes: list[str] = []
    title = column or book.assignment or "graspgrade"
    if column is None:
        notes.append(f"no --column: Canvas will create a new assignment {title!r} (or take "
                     f"the one of exactly that name), worth {book.max_score:g} points; give "
                     "--column \"Name (id)\" (the assignment's header in a Canvas gradebook "
                     "export) to fill an existing one")
    elif not CANVAS_ASSIGNMENT.search(column):
        notes.append(f"--column {column!r} has no assignment id (\"Name (12345)\"): Canvas will "
                     "match an assignment by that exact name, or create a new one")
    if column is not None and roster is not None and roster.points.get(column):
        try:
            points = float(roster.points[column])
        except ValueError:
            points = None
        if points is not None and points != book.max_score:
            notes.append(f"{column!r} is worth {points:g} points in Canvas, but these scores are "
                         f"out of {book.max_score:g}")
    keyed = []
    for row in _decided(book, notes):
        student = _canvas_student(row, roster, notes)
        if student is not None:
            keyed.append((student.id, row, student))
    keyed = _unique(keyed, "Canvas user", notes)
    table: list[list[Any]] = [[*CANVAS_HEADER, title]]
    if column is None:
        table.append([POINTS_POSSIBLE, "", "", "", "", book.max_score])
    table += [[*_canvas_name(student, notes), row.total] for _, row, student in keyed]
    if roster is not None:
        graded = {key for key, _, _ in keyed}
        notes += _absent([s.name or s.id for s in roster.students if s.id not in graded])
    notes += _late_note([row for _, row, _ in keyed])
    return Export(csv_text(table), len(keyed), tuple(notes))


# ----------------------------------------------------------------------------- Gradescope

def _gradescope_match(row: GradeRow, roster: tuple[GradescopeStudent, ...],
                      notes: list[str]) -> GradescopeStudent | None:
    """The roster student ``row`` is: by email, else SID, else name (a name two students
    share matches neither)."""
    email, sid = row.ids.get("email", ""), row.ids.get("sid", "")
    if email:
        found = [s for s in roster if s.email.casefold() == email.casefold()]
    elif sid:
        found = [s for s in roster if s.sid == sid]
    else:
        keys = _name_keys(row.name)
        found = [s for s in roster if keys & s.names]
        if len(found) > 1:
            notes.append(f"{row.submission}: {len(found)} roster students are named "
                         f"{_one_line(row.name)!r}; not matched by name")
    return found[0] if len(found) == 1 else None


def gradescope_csv(book: Gradebook,
                   roster: tuple[GradescopeStudent, ...] | None = None) -> Export:
    """A per-student score file for Gradescope, keyed by email where known, else by SID;
    with a roster, a missing email or SID is filled in from the student found by the other,
    or by name.  Roster students with no submission are omitted, as for Canvas."""
    notes: list[str] = []
    keyed = []
    for row in _decided(book, notes):
        name = _one_line(row.name or row.student)
        sid, email = row.ids.get("sid", ""), row.ids.get("email", "")
        found = _gradescope_match(row, roster, notes) if roster is not None else None
        if found is not None:
            name, sid, email = found.name or name, sid or found.sid, email or found.email
        if not (email or sid):
            how = ("nor is its name in the roster" if roster is not None else
                   "give --roster (a Gradescope roster download) to find it by name")
            notes.append(f"left out {row.submission}: no email or SID, so Gradescope cannot "
                         f"match it; {how}")
            continue
        if roster is not None and found is None:
            notes.append(f"{row.submission} ({email or sid}) is not in the roster; kept by its "
                         + ("email" if email else "SID"))
        keyed.append((email or sid, row, (name, sid, email)))
    keyed = _unique(keyed, "the student", notes)
    table: list[list[Any]] = [list(GRADESCOPE_HEADER)]
    table += [[*student, row.total] for _, row, student in keyed]
    if roster is not None:
        emails = {email.casefold() for _, _, (_, _, email) in keyed if email}
        sids = {sid for _, _, (_, sid, _) in keyed if sid}
        notes += _absent([s.name or s.email or s.sid for s in roster
                          if s.email.casefold() not in emails and s.sid not in sids])
    notes += _late_note([row for _, row, _ in keyed])
    return Export(csv_text(table), len(keyed), tuple(notes))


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
        table.append([row.submission, _one_line(row.student), _one_line(row.name),
                      *(row.ids.get(k, "") for k in id_keys), row.total, row.raw_total,
                      row.penalty, row.max, "yes" if row.late else "no", row.status, *cells,
                      overridden, "; ".join(_one_line(w) for w in row.warnings)])
    waiting = sum(r.undecided for r in book.rows)
    notes = ((f"{_count(waiting, 'submission')} still needing review: totals provisional",)
             if waiting else ())
    return Export(csv_text(table), len(book.rows), notes)


# ----------------------------------------------------------------------------- entry point

def export_grades(book: Gradebook, target: str, *, column: str | None = None,
                  roster: Path | None = None) -> Export:
    """``book`` as ``target`` (one of :data:`TARGETS`), with the roster file if given."""
    if target == "canvas":
        return canvas_csv(book, column, read_canvas_roster(roster) if roster else None)
    if target == "gradescope":
        return gradescope_csv(book, read_gradescope_roster(roster) if roster else None)
    if target == "csv":
        return plain_csv(book)
    raise ValueError(f"unknown export target {target!r}")
