"""Canvas's gradebook import file.

The header is ``Student, ID, SIS User ID, SIS Login ID, Section`` and one assignment column;
Canvas matches each row to a student by ``ID`` (the Canvas user id), else by SIS User ID or
SIS Login ID, and the column to an assignment by ``Name (id)``, creating a new assignment
for a column it cannot match.  The score is the final total.  A ``    Points Possible`` row
(as in Canvas's own exports) is written only when the column is a new assignment: Canvas's
importer reads that row as the assignment's points, and for an existing assignment it would
change them.  A roster (a Canvas gradebook export) fills in names, SIS ids and sections.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from autograder.course.lms.grades import (
    Export,
    ExportError,
    Gradebook,
    GradeRow,
    cell,
    column,
    decided,
    late_note,
    one_line,
    read_table,
    roster_left_out,
    unique,
)
from autograder.report.safetext import csv_text

CANVAS_HEADER = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
POINTS_POSSIBLE = "    Points Possible"
"""The first cell of the row of Canvas's export that gives each assignment's points
(Canvas's importer finds it by the words ``Points Possible`` in the first cell)."""
CANVAS_TEST_STUDENT = "Student, Test"
"""The student Canvas adds to every course for its Student View; never a real student."""
CANVAS_ASSIGNMENT = re.compile(r"\(\d+\)\s*$")
DIGITS = re.compile(r"[0-9]+")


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
    header, rows = read_table(path, "a Canvas gradebook export")
    where = [column(header, name) for name in CANVAS_HEADER]
    if where[0] is None or where[1] is None:
        raise ExportError(f"the roster {path} has no Student and ID columns: is it a Canvas "
                          "gradebook export?")
    students, points = [], {}
    for row in rows:
        name, canvas_id = cell(row, where[0]), cell(row, where[1])
        if "Points Possible" in name:
            points = {h: cell(row, i) for i, h in enumerate(header)}
        elif canvas_id and name != CANVAS_TEST_STUDENT:
            students.append(CanvasStudent(*(cell(row, i) for i in where)))
    return CanvasRoster(tuple(students), points)


# ----------------------------------------------------------------------------- Canvas

def _canvas_id(row: GradeRow) -> str:
    """The row's Canvas user id, if it is one (all digits)."""
    canvas_id = row.ids.get("canvas", "")
    return canvas_id if DIGITS.fullmatch(canvas_id) else ""


def _in_roster(row: GradeRow, roster: CanvasRoster) -> CanvasStudent | None:
    """The roster's student ``row`` is: by its Canvas user id, else by its SIS id."""
    canvas_id, sid = _canvas_id(row), row.ids.get("sid", "")
    return (roster.by_id(canvas_id) if canvas_id else None) or (
        roster.by_sis(sid) if sid and not canvas_id else None)


def _canvas_student(row: GradeRow, roster: CanvasRoster | None,
                    notes: list[str]) -> CanvasStudent | None:
    """Who ``row`` is in Canvas: by its Canvas user id, else (with a roster) by its SIS id;
    ``None``, with a note, when Canvas could not tell."""
    canvas_id = _canvas_id(row)
    if row.ids.get("canvas") and not canvas_id:
        notes.append(f"{row.submission}: {row.ids['canvas']!r} is not a Canvas user id; ignored")
    sid = row.ids.get("sid", "")
    if roster is not None:
        found = _in_roster(row, roster)
        if found is not None:
            return found
        if canvas_id:
            notes.append(f"{row.submission} (Canvas user {canvas_id}) is not in the roster; "
                         "kept by its Canvas id (Canvas lists an id not in the course as an "
                         "unknown student)")
    if canvas_id:
        return CanvasStudent(one_line(row.name or row.student), canvas_id)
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
    for row in decided(book, notes):
        student = _canvas_student(row, roster, notes)
        if student is not None:
            keyed.append((student.id, row, student))
    claimed = {key for key, _, _ in keyed}  # (by a submission, exported or not)
    keyed = unique(keyed, "Canvas user", notes)
    table: list[list[Any]] = [[*CANVAS_HEADER, title]]
    if column is None:
        table.append([POINTS_POSSIBLE, "", "", "", "", book.max_score])
    table += [[*_canvas_name(student, notes), row.total] for _, row, student in keyed]
    if roster is not None:
        waiting = {found.id for row in book.rows
                   if row.undecided and (found := _in_roster(row, roster)) is not None}
        left = [s for s in roster.students if s.id not in claimed]
        notes += roster_left_out([s.name or s.id for s in left if s.id not in waiting],
                                 [s.name or s.id for s in left if s.id in waiting])
    notes += late_note([row for _, row, _ in keyed])
    return Export(csv_text(table), len(keyed), tuple(notes))
