"""How a batch shows its progress: a rich bar on a terminal, plain lines anywhere else.

Submission names and errors are students' text: they are made printable, and given to rich
as text, never as markup."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager

from autograder.course.batch import Progress
from autograder.course.gradebook import Row, final_total
from autograder.course.lms.grades import count
from autograder.report.safetext import one_line


@contextmanager
def batch_progress(interactive: bool | None = None) -> Iterator[Callable[[Progress, Row | None],
                                                                         None]]:
    """A callback for :meth:`autograder.course.batch.Batch.run` that shows count, ETA and
    failures.

    The count is of the submissions this run grades, not of the folder: a rerun that grades
    2 of 8 shows 2/2, as the line after it says "2 graded now" (and ``review``, "2 graded
    again"); with nothing to grade, no bar is shown."""
    interactive = sys.stderr.isatty() if interactive is None else interactive
    if not interactive:
        def plain(progress: Progress, row: Row | None) -> None:
            if row is None:
                for note in progress.renamed:
                    print(f"note: {one_line(note)}", file=sys.stderr)
                unchanged = ("" if not progress.skipped else
                             ", all unchanged since the last run" if not progress.to_grade else
                             f", {progress.skipped} unchanged since the last run: grading "
                             f"{progress.to_grade}")
                print(f"{count(progress.total, 'submission')}{unchanged}", file=sys.stderr,
                      flush=True)
            else:
                print(f"[{progress.graded}/{progress.to_grade}] {one_line(row.submission)}: "
                      f"{final_total(row):g}/{row.max:g} ({row.status})", file=sys.stderr,
                      flush=True)
        yield plain
        return

    with ExitStack() as stack:
        shown = []  # the bar and its task, once there is something to grade

        def live(progress: Progress, row: Row | None) -> None:
            if row is None:
                for note in progress.renamed:
                    print(f"note: {one_line(note)}", flush=True)
                if progress.to_grade:
                    bar = stack.enter_context(_bar())
                    shown.extend((bar, bar.add_task("grading", total=progress.to_grade,
                                                    failed=0)))
                return
            bar, task = shown
            bar.update(task, completed=progress.graded, failed=progress.failed)
            if row.status == "error":
                from rich.text import Text

                bar.console.print(Text.assemble((one_line(row.submission), "red"),
                                                f": {one_line('; '.join(row.errors))}"))
        yield live


def _bar():
    """rich's bar of count, failures, time and ETA.  (rich is imported here, not at the top:
    it takes 0.1 s, which a rerun with nothing to grade would spend for no bar.)"""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    return Bar(TextColumn("grading"), BarColumn(), MofNCompleteColumn(),
               TextColumn("[red]{task.fields[failed]} with errors"), TimeElapsedColumn(),
               TextColumn("ETA"), TimeRemainingColumn(), transient=False)
