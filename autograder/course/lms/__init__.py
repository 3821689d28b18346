"""Grade exports an LMS imports as they are, made from a batch's ``grades.json``.

``graspgrade batch FOLDER --out OUT`` leaves ``OUT/grades.json``: the class's final grades
(TA overrides and late penalties applied), one row per student of each submission, with
what is known of the student (a Canvas user id, a student id, an email).  This module reads
that file (:mod:`~autograder.course.lms.grades`) and nothing else, and writes one of the
files of :data:`EXPORTERS` from it, each a module of this package: ``canvas`` (Canvas's
gradebook import), ``gradescope`` (Gradescope's scores upload) and ``csv`` (a sheet).  A new
export is a module and one entry of :data:`EXPORTERS`; the command line offers every entry.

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

from collections.abc import Callable
from pathlib import Path

from autograder.course.lms import canvas, gradescope, sheet
from autograder.course.lms.grades import Export, ExportError, Gradebook, load_grades

Exporter = Callable[[Gradebook, "str | None", "Path | None"], Export]
"""An export: the gradebook, the ``--column`` and the ``--roster`` file (either may be None)."""

EXPORTERS: dict[str, Exporter] = {
    "canvas": lambda book, column, roster: canvas.canvas_csv(
        book, column, canvas.read_canvas_roster(roster) if roster else None),
    "gradescope": lambda book, column, roster: gradescope.gradescope_csv(
        book, gradescope.read_gradescope_roster(roster) if roster else None),
    "csv": lambda book, column, roster: sheet.plain_csv(book),
}
"""Every export the ``export`` command offers, by its ``--to`` name."""

__all__ = ["EXPORTERS", "Export", "ExportError", "export_grades", "load_grades"]


def export_grades(book: Gradebook, target: str, *, column: str | None = None,
                  roster: Path | None = None) -> Export:
    """``book`` as ``target`` (one of :data:`EXPORTERS`), with the roster file if given."""
    return EXPORTERS[target](book, column, roster)
