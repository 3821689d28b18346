"""How a batch shows its progress: a rich bar on a terminal, plain lines anywhere else.

Submission names and errors are students' text: they are made printable, and given to rich
as text, never as markup."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from autograder.course.batch import Progress
from autograder.course.gradebook import Row, final_total
from autograder.report.safetext import one_line


@contextmanager
def batch_progress(interactive: bool | None = None) -> Iterator[Callable[[Progress, Row | None],
                                                                         None]]:
    """A callback for :meth:`autograder.course.batch.Batch.run` that shows count, ETA and
    failures."""
    interactive = sys.stderr.isatty() if interactive is None else interactive
    if not interactive:
        def plain(progress: Progress, row: Row | None) -> None:
            if row is None:
                for note in progress.renamed:
                    print(f"note: {one_line(note)}", file=sys.stderr)
                print(f"{progress.total} submissions" + (
                    f", {progress.skipped} unchanged since the last run" if progress.skipped
                    else ""), file=sys.stderr, flush=True)
            else:
                print(f"[{progress.done}/{progress.total}] {one_line(row.submission)}: "
                      f"{final_total(row):g}/{row.max:g} ({row.status})", file=sys.stderr,
                      flush=True)
        yield plain
        return

    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar
    from rich.text import Text

    with Bar(TextColumn("grading"), BarColumn(), MofNCompleteColumn(),
             TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(),
             TextColumn("ETA"), TimeRemainingColumn(), transient=False) as bar:
        task = bar.add_task("grading", total=None, failed=0)

        def live(progress: Progress, row: Row | None) -> None:
            bar.update(task, total=progress.total, completed=progress.done,
                       failed=progress.failed)
            if row is None:
                for note in progress.renamed:
                    bar.console.print(Text(f"note: {one_line(note)}"))
            elif row.status == "error":
                bar.console.print(Text.assemble((one_line(row.submission), "red"),
                                                f": {one_line('; '.join(row.errors))}"))
        yield live
