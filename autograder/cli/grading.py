"""The commands that grade one submission: ``grade`` (for TAs) and ``check`` (for students,
and the only command of the student kit)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import click

from assignment import sealed_key
from autograder.cli.common import (
    ASSIGNMENT_OPTION,
    SUBMISSION,
    colour,
    friendly,
    load,
    note_environment,
    note_unconfined,
)
from autograder.grading.pipeline import grade as run_pipeline
from autograder.report.safetext import printable
from autograder.sandbox import confinement_gaps
from autograder.storage import write_atomically


@click.command()
@SUBMISSION
@click.option("--format", "fmt", type=click.Choice(["text", "md", "html", "json"]),
              default="text", show_default=True)
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the report to FILE instead of printing it (the figures the "
                   "hand-in drew, and its PDF write-ups, go beside it in STEM.files/).")
@click.option("--reveal/--no-reveal", default=None,
              help="Show the expected answers next to wrong ones (default: the "
                   "assignment's reveal policy, off for the bundled ones).")
@click.option("--executed", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Also write each notebook as executed (outputs filled in) into this folder.")
@ASSIGNMENT_OPTION
@friendly
def grade(path: Path, fmt: str, out: Path | None, reveal: bool | None, executed: Path | None,
          assignment_path: Path | None) -> None:
    """Grade one submission and print or write its report (for TAs).

    A wrong answer is traced to the student's first wrong intermediate step (with
    --reveal, the reference's entries there too; JSON: first_wrong_step).  What cannot be
    decided -- too slow or too large to judge, many unnamed guesses, an answer only printed --
    is needs-review with the reason.  Exit status is 0 whenever grading ran, whatever the
    score.
    """
    assignment = load(assignment_path)
    with ThreadPoolExecutor(1) as probe:  # the grader's own probe, while the runs run
        gaps = probe.submit(confinement_gaps, assignment.limits)
        report = run_pipeline(path, assignment,
                              reveal=assignment.reveal if reveal is None else reveal)
    # (after the run, not at the top: render imports sympy, 0.3 s that the pipeline spends
    # while the children run)
    from autograder.report.render import render_report, with_files

    if out is None:
        click.echo(render_report(report, fmt, color=fmt == "text" and colour()), nl=False)
    else:
        report = with_files(report, out.parent, out.stem)
        write_atomically(out, render_report(report, fmt))
        click.echo(f"{printable(report.submission)}: {report.score:g} / {report.max_score:g}"
                   f" -> {out}")
    for run in report.runs if executed else ():
        if run.executed is not None:
            target = executed / report.submission / run.file
            write_atomically(target, run.executed)
            click.echo(f"executed notebook -> {printable(str(target))}", err=True)
    note_unconfined(gaps.result())
    note_environment(assignment)


@click.command()
@SUBMISSION
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True,
              help="json: the report's JSON as `grade --format json` writes it, without "
                   "any expected answer.")
@ASSIGNMENT_OPTION
@friendly
def check(path: Path, fmt: str, assignment_path: Path | None) -> None:
    """Check your work before you hand it in (for students).

    Shows each question's verdict, where your answer was found, what mistake it looks like
    and, for a wrong answer, the first step of your computation that went wrong (your Jq2,
    your Kfp1 ...) with your own entries there -- never the expected answers themselves.
    Edit the course's scripts in place, or split or paste them as you like: the
    intermediates (Kb1, Kb2, Jq2 ...) are read as steps, never as answers.
    """
    assignment = load(assignment_path)
    with ThreadPoolExecutor(1) as probe:  # the grader's own probe, while the runs run
        gaps = probe.submit(confinement_gaps, assignment.limits)
        report = run_pipeline(path, assignment, reveal=False, key=sealed_key())
    # (after the run, not at the top: see grade)
    from autograder.report.render import self_check_report

    click.echo(self_check_report(report, fmt, color=fmt == "text" and colour()), nl=False)
    note_unconfined(gaps.result(), own=True)
    note_environment(assignment, own=True)
