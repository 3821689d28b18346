"""A batch's progress counts what this run grades, as the line after it does: a rerun that
grades 2 of 8 shows 2/2, on a terminal's bar and in plain lines."""

import io

import pytest
import rich
from rich.console import Console

from autograder.cli.progress import batch_progress
from autograder.course.batch import Progress
from autograder.course.gradebook import Row


def rerun(show, total=8, unchanged=6):
    """Call ``show`` as :meth:`Batch.run` does for a rerun that grades ``total - unchanged``
    submissions, one failing."""
    progress = Progress(total, done=unchanged, skipped=unchanged)
    show(progress, None)
    for n in range(total - unchanged):
        progress.done += 1
        status = "error" if n == 0 else "graded"
        progress.failed += status == "error"
        show(progress, Row(f"s{n}", f"student {n}", 10.0, 100.0, status, errors=["a.py: crash"]))


@pytest.fixture
def terminal(monkeypatch):
    """What rich's bar draws, as on a terminal."""
    screen = io.StringIO()
    monkeypatch.setattr(rich, "_console", Console(file=screen, force_terminal=True, width=120))
    return screen


def test_the_bar_counts_only_the_submissions_graded_now(terminal):
    with batch_progress(interactive=True) as show:
        rerun(show)
    drawn = terminal.getvalue()
    assert "2/2" in drawn and "1 with errors" in drawn
    assert "/8" not in drawn


def test_a_rerun_with_nothing_to_grade_draws_no_bar(terminal):
    with batch_progress(interactive=True) as show:
        rerun(show, unchanged=8)
    assert "grading" not in terminal.getvalue()


def test_plain_lines_count_only_the_submissions_graded_now(capsys):
    with batch_progress(interactive=False) as show:
        rerun(show)
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["8 submissions, 6 unchanged since the last run: grading 2",
                     "[1/2] s0: 10/100 (error)", "[2/2] s1: 10/100 (graded)"]
    with batch_progress(interactive=False) as show:
        rerun(show, unchanged=8)
    assert capsys.readouterr().err == "8 submissions, all unchanged since the last run\n"
    with batch_progress(interactive=False) as show:
        rerun(show, total=1, unchanged=0)
    assert capsys.readouterr().err.splitlines()[0] == "1 submission"
