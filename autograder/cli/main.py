"""The ``graspgrade`` command: parses arguments and hands over to the pipeline's modules."""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import warnings
from pathlib import Path

import click

from autograder import __version__
from autograder.report.safetext import one_line, printable

def _assignment_path(ctx: click.Context, param: click.Parameter, value: str | None
                     ) -> Path | None:
    from autograder.authoring.assignment import AssignmentError, find_assignment

    try:
        return None if value is None else find_assignment(value)
    except AssignmentError as exc:
        raise click.BadParameter(str(exc)) from None


def _assignment_help() -> str:
    from assignment import DEFAULT, bundled

    return ("The assignment: an assignment.toml, a folder holding one, or a bundled one by "
            f"name ({', '.join(bundled())}; default: {DEFAULT}).")


ASSIGNMENT_OPTION = click.option(
    "--assignment", "assignment_path", metavar="TOML|FOLDER|NAME", default=None,
    callback=_assignment_path, help=_assignment_help())


def _quiet_libraries() -> None:
    """Library deprecation chatter is for developers, not for a student's report."""
    warnings.simplefilter("ignore")


def _load(assignment_path: Path | None):
    from autograder.authoring.assignment import AssignmentError, load_assignment

    try:
        return load_assignment(assignment_path, sealed=_kit())
    except AssignmentError as exc:
        raise click.ClickException(str(exc)) from None


def friendly(command):
    """Turn any unexpected failure into one line instead of a traceback (GRASPGRADE_DEBUG=1
    shows the traceback), and make every error's message printable."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        _quiet_libraries()
        from autograder.authoring.assignment import AssignmentError

        try:
            return command(*args, **kwargs)
        except click.ClickException as exc:  # it may quote a student's name or file
            exc.message = printable(exc.message)
            raise
        except AssignmentError as exc:  # (a reference that fails only when it is computed)
            raise click.ClickException(printable(str(exc))) from None
        except (click.exceptions.Exit, click.Abort, KeyboardInterrupt):
            raise
        except Exception as exc:
            if os.environ.get("GRASPGRADE_DEBUG"):
                raise
            raise click.ClickException(
                f"internal error ({type(exc).__name__}: {printable(str(exc))}); this is a bug in "
                "graspgrade, not in the submission. Rerun with GRASPGRADE_DEBUG=1 for details."
            ) from None

    return wrapper


@contextlib.contextmanager
def _overrides_checked():
    """A mistake in overrides.toml (or a decision that would make one) is the TA's to fix:
    one line saying where, not an internal error."""
    from autograder.course.overrides import OverrideError

    try:
        yield
    except OverrideError as exc:
        raise click.ClickException(str(exc)) from None


SUBMISSION = click.argument("path", type=click.Path(exists=True, path_type=Path))


KIT_HELP = """The student kit: check your work before you hand it in.

\b
    graspgrade check my_work/

PATH is a .py file, a notebook (.ipynb), a folder of them, or a .zip.  The kit carries no
answers, only a sealed key that can confirm one: it gives the verdicts, mistakes and first
wrong steps the course's grader gives, and never an expected value."""


def _kit() -> bool:
    """Whether this is the student kit, which offers ``check`` alone."""
    from assignment import sealed_key

    return sealed_key() is not None


class _Commands(click.Group):
    """The built-in commands, and any an installed package adds: an entry point in the
    ``graspgrade.commands`` group naming a click command (an assignment's own tools)."""

    def _plugins(self) -> dict[str, object]:
        from importlib.metadata import entry_points

        return {e.name: e for e in entry_points(group="graspgrade.commands")}

    def format_help_text(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        if not _kit():
            return super().format_help_text(ctx, formatter)
        formatter.write_paragraph()
        with formatter.indentation():
            formatter.write_text(KIT_HELP)

    def list_commands(self, ctx: click.Context) -> list[str]:
        if _kit():
            return ["check"]
        return sorted({*super().list_commands(ctx), *self._plugins()})

    def resolve_command(self, ctx: click.Context, args: list[str]) -> tuple:
        if _kit() and args and args[0] != "check" and not args[0].startswith("-"):
            ctx.fail(f"No such command {args[0]!r}: the student kit has 'check' only.")
        return super().resolve_command(ctx, args)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if _kit() and name != "check":
            return None
        found = super().get_command(ctx, name)
        if found is None and name in self._plugins():
            found = self._plugins()[name].load()
        return found


@click.group(cls=_Commands,
             context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="graspgrade")
def main() -> None:
    """An autograder for symbolic robotics assignments, defined as data: the bundled week 3
    (grasp stiffness, Cutkosky & Kao 1989) and week 5 (rolling contact, Montana 1988), or
    your own (--assignment).

    \b
    Students:     graspgrade check my_work/        hints before you hand in (or the kit)
    TAs:          graspgrade grade submission.zip  one report (text, md, html or json)
                  graspgrade batch FOLDER --out DIR  a whole class: gradebook, reports, summary
                  graspgrade review DIR            decide needs-review items, regrade requests
                  graspgrade export DIR --to canvas  grades for Canvas, Gradescope or a sheet
                  graspgrade gradescope --package autograder.zip   for Gradescope
    Instructors:  graspgrade handout --out DIR     starter files, handout and student kit
                  graspgrade kit --out DIR         the student kit alone: check, no answers
                  graspgrade reference             the answers, computed from first principles
    Everyone:     graspgrade demo                  grade the bundled sample submissions
    Assignment:   --assignment week3|week5|path/to/assignment.toml on every command
                  that grades or builds (review and export use the batch's own)

    A submission (PATH) is a .py file, a notebook (.ipynb), a folder of them, or a .zip:
    the course's scripts edited in place, copied per question or pasted into one notebook
    are all read as meant, and a wrong answer is traced to the first wrong step of its
    computation.
    Each file runs in its own sandboxed process (notebooks in a real Jupyter kernel) with
    time, memory and output limits; a failing file or cell costs only the questions it was
    meant to answer.  Where the kernel allows, student code also gets no network, a private
    process tree and no view of the grader's files (and, run as root as on Gradescope, a
    user of its own); grade, batch and gradescope say on stderr what the machine refused.
    """


@main.command()
@SUBMISSION
@click.option("--format", "fmt", type=click.Choice(["text", "md", "html", "json"]),
              default="text", show_default=True)
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write the report to FILE instead of printing it.")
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
    from concurrent.futures import ThreadPoolExecutor

    from autograder.grading.pipeline import grade as run_pipeline
    from autograder.sandbox import confinement_gaps
    from autograder.storage import write_atomically

    assignment = _load(assignment_path)
    with ThreadPoolExecutor(1) as probe:  # the grader's own probe, while the runs run
        gaps = probe.submit(confinement_gaps, assignment.limits)
        report = run_pipeline(path, assignment,
                              reveal=assignment.reveal if reveal is None else reveal)
    from autograder.report.render import render_report  # after the run: it imports sympy

    if out is None:
        click.echo(render_report(report, fmt, color=fmt == "text" and _colour()), nl=False)
    else:
        write_atomically(out, render_report(report, fmt))
        click.echo(f"{printable(report.submission)}: {report.score:g} / {report.max_score:g}"
                   f" -> {out}")
    for run in report.runs if executed else ():
        if run.executed is not None:
            target = executed / report.submission / run.file
            write_atomically(target, run.executed)
            click.echo(f"executed notebook -> {printable(str(target))}", err=True)
    _note_unconfined(gaps.result())


def _note_waiting(out: Path, rows, unmatched) -> None:
    """Tell the TA, on stderr, what the batch leaves to a person: review items, stale
    decisions, late penalties to decide, decisions that name no submission."""
    from autograder.course.gradebook import waiting

    for line in waiting(rows, unmatched):
        click.echo(f"note: {one_line(line)}", err=True)
    if rows and waiting(rows, ()):
        click.echo(f"note: decide them with `graspgrade review {printable(str(out))}`",
                   err=True)


def _note_unconfined(gaps: tuple[str, ...], *, own: bool = False) -> None:
    """Say, on stderr, which protections the sandbox could not apply here (found by the
    grader's probe, never reported by student code; printable characters only): to a TA,
    or (``own``) to a student checking their own code on their own machine."""
    shown = "; ".join("".join(c for c in gap if c.isprintable()) for gap in gaps)
    if shown and own:
        click.echo(f"note: your code ran without: {shown}. It is your own code on your own "
                   "machine, so that is fine here; the course's grader applies every limit.",
                   err=True)
    elif shown:
        click.echo(f"note: student code ran without: {shown}. See 'Threat model' in the "
                   "README.", err=True)


@main.command()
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
    from concurrent.futures import ThreadPoolExecutor

    from assignment import sealed_key

    from autograder.grading.pipeline import grade as run_pipeline
    from autograder.sandbox import confinement_gaps

    assignment = _load(assignment_path)
    with ThreadPoolExecutor(1) as probe:  # the grader's own probe, while the runs run
        gaps = probe.submit(confinement_gaps, assignment.limits)
        report = run_pipeline(path, assignment, reveal=False, key=sealed_key())
    from autograder.report.render import self_check_report  # after the run: it imports sympy

    click.echo(self_check_report(report, fmt, color=fmt == "text" and _colour()), nl=False)
    _note_unconfined(gaps.result(), own=True)


@main.command()
@click.argument("folder", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for gradebook.csv, summary.html/.md and reports/.")
@click.option("--jobs", type=click.IntRange(1, 256), default=None,
              help="Submissions graded at once (default: all cores).")
@click.option("--force", is_flag=True, help="Regrade everything, changed or not.")
@ASSIGNMENT_OPTION
@friendly
def batch(folder: Path, out: Path, jobs: int | None, force: bool,
          assignment_path: Path | None) -> None:
    """Grade every submission in FOLDER (for TAs).

    Each entry of FOLDER is one submission (file, folder or .zip); Canvas exports
    (name_[late_]12345_67890_file.py) are grouped per student, keeping the late flag and
    grading only the newest of a file handed in again (file-1.py, file-2.py), and Gradescope
    exports (submission_NNN/ with submission_metadata.yml) keep the students' names and ids.
    Writes OUT/gradebook.csv and grades.json, OUT/summary.html and .md, the staff's
    OUT/reports/<submission>.html|.md|.json (and .notebook.html, the notebook as it ran), and
    the students' OUT/feedback/<submission>.html|.md, without expected answers.  The
    decisions in OUT/overrides.toml (see `graspgrade review`) are applied to all of them, and
    the assignment's [late] policy to the totals.  A rerun grades only what changed (files or
    decisions); Ctrl-C stops within seconds and keeps every finished row.
    """
    from autograder.course.batch import Batch, BatchError, assignment_for
    from autograder.cli.progress import batch_progress
    from autograder.grading.pipeline import default_jobs
    from autograder.sandbox import confinement_gaps

    try:
        assignment_path, note = assignment_for(out, assignment_path)
    except BatchError as exc:
        raise click.ClickException(str(exc)) from None
    if note:
        click.echo(f"note: {note}", err=True)
    assignment = _load(assignment_path)
    _note_unconfined(confinement_gaps(assignment.limits))
    _expected(assignment)  # builds the cache the workers share, and warns the author
    with _overrides_checked():
        runner = Batch(folder, out, assignment, jobs=jobs or default_jobs(), force=force,
                       assignment_path=assignment_path)
    with batch_progress() as show:
        entries, progress, interrupted = runner.run(show)
    graded = progress.done - progress.skipped
    rows = runner.rows(entries)
    failed = sum(row.status == "error" for row in rows)
    click.echo(f"{len(entries)} submissions: {graded} graded now, {progress.skipped} unchanged, "
               f"{failed} with errors -> {out / 'gradebook.csv'}, {out / 'summary.html'}")
    _note_waiting(out, rows, runner.unmatched)
    if interrupted:
        click.echo("interrupted: the gradebook holds every finished submission; run the same "
                   "command again to grade the rest", err=True)
        raise SystemExit(130)


@main.command()
@click.argument("out", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--submission", default=None,
              help="Only this submission (the gradebook's submission or student column).")
@click.option("--question", "questions", multiple=True,
              help="Review this question of --submission whatever its verdict (a regrade "
                   "request); repeatable.")
@click.option("--verdict", type=click.Choice(["correct", "partial", "incorrect"]), default=None,
              help="Record this decision without asking (needs --submission and --question).")
@click.option("--score", type=float, default=None,
              help="The points for the decision (default: all for correct, none for "
                   "incorrect).")
@click.option("--penalty", type=float, default=None,
              help="Record the late penalty of --submission, in points, without asking.")
@click.option("--comment", default="", help="Why, in a sentence the student will read.")
@click.option("--by", default=None, help="Who decided (default: your login name; students "
                                         "see 'course staff').")
@click.option("--no-regrade", is_flag=True,
              help="Only record the decisions; the next batch applies them.")
@friendly
def review(out: Path, submission: str | None, questions: tuple[str, ...], verdict: str | None,
           score: float | None, penalty: float | None, comment: str, by: str | None,
           no_regrade: bool) -> None:
    """Decide what the grader left to a person, or a regrade request (for TAs).

    Walks what waits for a person in the batch in OUT (or in --submission): needs-review
    questions, decisions gone stale because the files changed, and late penalties the late
    policy cannot work out; with --question, the questions named, whatever their verdict.
    It shows each with the report's evidence and asks for a verdict and points (or the
    points to take for lateness) and a comment.  Each decision is added to OUT/overrides.toml
    (which you may also edit by hand) with who and when, and the submissions decided are
    graded again, so their reports, the gradebook and the summary say "decided by ...".
    Every later batch, --force or not, applies them; a decision whose submission's files
    have changed since is flagged stale and not applied.
    """
    from autograder.course.review import ReviewError, ask_in_terminal, batch_origin, items, walk

    flags = verdict is not None or score is not None
    if flags and not (submission and questions):
        raise click.UsageError("--verdict and --score record a decision about one question: "
                               "give --submission and --question too")
    if penalty is not None and (not submission or questions or flags):
        raise click.UsageError("--penalty records the late penalty of one submission: give "
                               "--submission, and no --question, --verdict or --score")
    try:
        origin = batch_origin(out)
        assignment = _load(origin.assignment)
        found = items(out, submission, questions, late=penalty is not None)
    except ReviewError as exc:
        raise click.ClickException(str(exc)) from None
    if penalty is not None:
        answers = lambda item: {"penalty": penalty, "comment": comment}  # noqa: E731
    elif flags:
        answers = lambda item: {"verdict": verdict, "score": score,  # noqa: E731
                                "comment": comment}
    else:
        if not found:
            click.echo("Nothing to review: nothing waits for a person" +
                       (f" in {printable(submission)}." if submission else "."))
            return
        click.echo(f"{len(found)} to review; [q] stops, keeping what is decided.")
        answers = functools.partial(ask_in_terminal, color=_colour(),
                                    max_score=assignment.max_score)
    decided, stopped = walk(out, found, assignment, answers, by, click.echo)
    from autograder.course.overrides import FILE

    click.echo(f"{len(decided)} decision(s) recorded in {printable(str(out / FILE))}")
    if decided and not no_regrade:
        _regrade(out, origin, assignment)
    if stopped is not None:
        raise click.ClickException(str(stopped))


def _regrade(out: Path, origin, assignment) -> None:
    """Grade again what the decisions just recorded change, in the batch's own folder
    (``origin``: the batch's :class:`~autograder.course.batch.LastRun`)."""
    folder = origin.folder
    if not folder.is_dir():
        click.echo(f"The batch's folder {printable(str(folder))} is gone: run `graspgrade "
                   f"batch FOLDER --out {printable(str(out))}` to apply them.", err=True)
        return
    from autograder.course.batch import Batch
    from autograder.cli.progress import batch_progress
    from autograder.grading.pipeline import default_jobs

    with _overrides_checked():
        runner = Batch(folder, out, assignment, jobs=default_jobs(),
                       assignment_path=origin.assignment)
    with batch_progress() as show:
        _, progress, _ = runner.run(show)
    click.echo(f"applied: {progress.done - progress.skipped} submission(s) graded again -> "
               f"{printable(str(out / 'gradebook.csv'))}")


@main.command()
@click.argument("folder", metavar="OUT", type=click.Path(file_okay=False, path_type=Path))
@click.option("--to", "target", type=click.Choice(["canvas", "gradescope", "csv"]),
              required=True, help="The file to make (see above).")
@click.option("--out", "dest", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Write it to FILE instead of printing it.")
@click.option("--roster", type=click.Path(exists=True, dir_okay=False, path_type=Path),
              default=None, help="canvas: a Canvas gradebook export; gradescope: a Gradescope "
                                 "roster download. Fills in names, ids and sections.")
@click.option("--column", default=None,
              help='canvas: the assignment\'s column, "Name (id)" as in a Canvas gradebook '
                   "export (default: a new assignment named after this one).")
@friendly
def export(folder: Path, target: str, dest: Path | None, roster: Path | None,
           column: str | None) -> None:
    """Export the grades of `batch --out OUT` for an LMS (for TAs).

    Reads OUT/grades.json (final totals: overrides and late penalties applied).

    \b
    --to canvas      Canvas's gradebook import CSV, matched by Canvas user id.
                     In Canvas: Grades > Import, choose the file, check the preview.
    --to gradescope  one row per student (Name, SID, Email, Score), keyed by email or SID.
                     In Gradescope: upload it as the assignment's scores, with its Email
                     (or SID) column as the student's identifier.
    --to csv         every submission with its ids, total, penalty, per-question scores,
                     overrides and warnings, for a spreadsheet or a hand-made import.

    Rows that cannot be matched to a student, two submissions claiming one student, and
    grades still waiting for a person (needing review, a decision gone stale, a late penalty
    to decide: see `graspgrade review`) are left out, each said on stderr, as are roster
    students with no submission (left blank, so their LMS grade stays as it is).
    """
    from autograder.course.lms import ExportError, export_grades, load_grades
    from autograder.storage import write_atomically

    if column is not None and target != "canvas":
        raise click.UsageError("--column is for --to canvas")
    if roster is not None and target == "csv":
        raise click.UsageError("--roster is for --to canvas or --to gradescope")
    try:
        result = export_grades(load_grades(folder), target, column=column, roster=roster)
    except ExportError as exc:
        raise click.ClickException(printable(str(exc))) from None
    for note in result.notes:
        click.echo(f"note: {printable(note)}", err=True)
    if dest is None:
        click.echo(result.text, nl=False)
    else:
        write_atomically(dest, result.text)
        click.echo(f"{target}: {result.students} students -> {dest}")


@main.command()
@click.option("--package", "package", type=click.Path(dir_okay=False, path_type=Path),
              default=None, help="Build the autograder zip to upload to Gradescope, and stop.")
@click.option("--root", type=click.Path(file_okay=False, path_type=Path),
              default=Path("/autograder"), show_default=True,
              help="Gradescope's folder (holding submission/ and results/).")
@ASSIGNMENT_OPTION
@friendly
def gradescope(package: Path | None, root: Path, assignment_path: Path | None) -> None:
    """Gradescope: build the autograder zip, or grade inside Gradescope.

    With --package OUT.zip: write setup.sh, run_autograder, a wheel of this graspgrade and
    the assignment's folder (--assignment; not its samples) into OUT.zip, ready to upload as
    a Gradescope autograder that grades that assignment.  Without it (as run_autograder
    does): grade ROOT/submission and write ROOT/results/results.json, one test per question,
    students' printed output hidden.  results.json is written even if grading fails.
    """
    from autograder.course.gradescope import build_package, grade_in_gradescope
    from autograder.sandbox import confinement_gaps

    if package is not None:
        members = build_package(package, _load(assignment_path))
        click.echo(f"{package}: {', '.join(members)}")
        return
    _note_unconfined(confinement_gaps(_load(assignment_path).limits))
    results = grade_in_gradescope(root, assignment_path)
    click.echo(f"{results['score']:g} points -> {root / 'results' / 'results.json'}")


@main.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder to write the handout into.")
@click.option("--solutions", is_flag=True,
              help="Also write the completed scripts and notebook into OUT/solutions/.")
@click.option("--masters", type=click.Path(exists=True, file_okay=False, path_type=Path),
              default=None, help="A folder of master files with its handout.toml (default: "
                                 "the handout/ folder beside the assignment.toml).")
@ASSIGNMENT_OPTION
@friendly
def handout(out: Path, solutions: bool, masters: Path | None,
            assignment_path: Path | None) -> None:
    """Generate the students' starter files and the handout (for instructors).

    Writes the starter scripts and notebook (a section per question) and handout.md/.html;
    with --solutions also the completed versions.  Everything is built from master files
    with solution markers and graded first, as handout.toml's [expect] says: the solutions
    must score full marks and the unmodified starters must be recognised as the mistakes it
    names, or nothing is written.
    """
    from autograder.authoring.handout import HandoutError, generate

    try:
        assignment = _load(assignment_path)
        _expected(assignment)
        written = generate(out, assignment, solutions=solutions, masters=masters)
    except HandoutError as exc:
        raise click.ClickException(str(exc)) from None
    for path in written:
        click.echo(str(path))


@main.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("graspgrade-demo"), show_default=True,
              help="Folder for the sample reports.")
@ASSIGNMENT_OPTION
@friendly
def demo(out: Path, assignment_path: Path | None) -> None:
    """Grade an assignment's sample submissions and write their reports to OUT.

    The samples (the samples/ folder beside the assignment.toml) include right answers in
    several styles and the typical mistakes, and the handout's unmodified starters are
    graded too; each gets an .html, .md, .json and .txt report.
    """
    from autograder.authoring.demo import DemoError, run_demo

    try:
        click.echo(run_demo(out, _load(assignment_path), color=_colour()), nl=False)
    except DemoError as exc:
        raise click.ClickException(str(exc)) from None


@main.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="The folder to write the kit's wheel into.")
@ASSIGNMENT_OPTION
@friendly
def kit(out: Path, assignment_path: Path | None) -> None:
    """Build the student kit: one wheel with `graspgrade check` and a sealed key (for
    instructors).

    Students install it with the one pip line this prints (the handout says it too) and run
    `graspgrade check` before they hand in, with the same verdicts, mistakes and first wrong
    steps as the full grader.  The kit holds no reference, sample, solution or answer: only
    salted hashes of the answers' values at a few points, which can confirm an answer but
    not print one (see 'The student kit' in the README).
    """
    from autograder.authoring.kit import build_kit

    assignment = _load(assignment_path)
    _expected(assignment)  # (its warnings)
    path = build_kit(out, assignment)
    size = path.stat().st_size
    click.echo(f"student kit -> {printable(str(path))} ({size / 1024:.0f} KB)")
    click.echo(f"students install it with:  pip install {printable(path.name)}")


def _colour() -> bool:
    return sys.stdout.isatty() and "NO_COLOR" not in os.environ


@main.command()
@click.option("--format", "fmt", type=click.Choice(["text", "latex", "json"]), default="text",
              show_default=True)
@ASSIGNMENT_OPTION
@friendly
def reference(fmt: str, assignment_path: Path | None) -> None:
    """Print every reference answer of the assignment (for instructors).

    The answers are computed by the assignment's reference functions, not typed in, and
    cached on disk (see GRASPGRADE_CACHE in the README).  Mistakes the assignment declares
    but no reference computation can show are listed on stderr.
    """
    from autograder.authoring.answer_sheet import reference_listing

    assignment = _load(assignment_path)
    expected = _expected(assignment)
    click.echo(reference_listing(assignment, expected, fmt), nl=False)


def _expected(assignment):
    """The assignment's reference answers, with its authoring warnings on stderr."""
    from autograder.authoring.assignment import AssignmentError
    from autograder.authoring.catalogue import load_expected

    try:
        expected = load_expected(assignment)
    except AssignmentError as exc:
        raise click.ClickException(str(exc)) from None
    for warning in expected.warnings:
        click.echo(f"warning: {warning}", err=True)
    return expected


def entry() -> None:
    """The console script: run the command, flush, and leave without tearing sympy down.

    Python spends about 0.1 s dismantling sympy's module graph at exit, longer than the
    grading after a short script; every file is closed and every temporary folder is gone by
    the time a command returns, so skipping that teardown loses nothing.
    """
    try:
        main()
        code = 0
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    entry()
