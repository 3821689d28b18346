"""One row per student for Gradescope, ``Name, SID, Email, Score``: keyed by email where it
is known, else by student id, the two identifiers Gradescope's roster and exports use.  A
roster (a Gradescope roster download) fills in an email or SID found by name.
"""

from __future__ import annotations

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
    name_keys,
    one_line,
    read_table,
    roster_left_out,
    unique,
)
from autograder.report.safetext import csv_text

GRADESCOPE_HEADER = ("Name", "SID", "Email", "Score")


@dataclass(frozen=True)
class GradescopeStudent:
    name: str
    sid: str
    email: str

    @property
    def names(self) -> set[str]:
        return name_keys(self.name)


def read_gradescope_roster(path: Path) -> tuple[GradescopeStudent, ...]:
    """A Gradescope roster download (``First Name, Last Name, SID, Email, Role, ...``, or a
    single ``Name`` column): its students."""
    header, rows = read_table(path, "a Gradescope roster download")
    first, last = column(header, "First Name"), column(header, "Last Name")
    full = column(header, "Name", "Full Name")
    sid, email = column(header, "SID", "Student ID"), column(header, "Email")
    role = column(header, "Role")
    if sid is None and email is None:
        raise ExportError(f"the roster {path} has no SID or Email column: is it a Gradescope "
                          "roster download?")
    students = []
    for row in rows:
        if role is not None and cell(row, role).casefold() not in ("", "student"):
            continue
        name = cell(row, full) or " ".join(
            part for part in (cell(row, first), cell(row, last)) if part)
        students.append(GradescopeStudent(name, cell(row, sid), cell(row, email)))
    return tuple(students)


# ----------------------------------------------------------------------------- Gradescope

def _in_roster(row: GradeRow,
               roster: tuple[GradescopeStudent, ...]) -> list[GradescopeStudent]:
    """The roster students ``row`` may be: by email, else SID, else name (one of them, or it
    is none of them)."""
    email, sid = row.ids.get("email", ""), row.ids.get("sid", "")
    if email:
        return [s for s in roster if s.email.casefold() == email.casefold()]
    if sid:
        return [s for s in roster if s.sid == sid]
    keys = name_keys(row.name)
    return [s for s in roster if keys & s.names]


def gradescope_csv(book: Gradebook,
                   roster: tuple[GradescopeStudent, ...] | None = None) -> Export:
    """A per-student score file for Gradescope, keyed by email where known, else by SID;
    with a roster, a missing email or SID is filled in from the student found by the other,
    or by name.  Roster students with no submission are omitted, as for Canvas."""
    notes: list[str] = []
    keyed = []
    for row in decided(book, notes):
        name = one_line(row.name or row.student)
        sid, email = row.ids.get("sid", ""), row.ids.get("email", "")
        candidates = _in_roster(row, roster) if roster is not None else []
        if len(candidates) > 1 and not (email or sid):
            notes.append(f"{row.submission}: {len(candidates)} roster students are named "
                         f"{one_line(row.name)!r}; not matched by name")
        found = candidates[0] if len(candidates) == 1 else None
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
    emails = {email.casefold() for _, _, (_, _, email) in keyed if email}
    sids = {sid for _, _, (_, sid, _) in keyed if sid}  # (by a submission, exported or not)
    keyed = unique(keyed, "the student", notes)
    table: list[list[Any]] = [list(GRADESCOPE_HEADER)]
    table += [[*student, row.total] for _, row, student in keyed]
    if roster is not None:
        waiting = {found[0] for row in book.rows
                   if row.undecided and len(found := _in_roster(row, roster)) == 1}
        left = [s for s in roster if s.email.casefold() not in emails and s.sid not in sids]
        notes += roster_left_out([s.name or s.email or s.sid for s in left if s not in waiting],
                                 [s.name or s.email or s.sid for s in left if s in waiting])
    notes += late_note([row for _, row, _ in keyed])
    return Export(csv_text(table), len(keyed), tuple(notes))
