"""The commands of a course's grading: ``batch``, ``review``, ``export``, ``compare`` (for
TAs), ``gradescope`` and ``prairielearn``."""

from __future__ import annotations

import functools
from pathlib import Path

import click

from autograder.cli.common import (
    ASSIGNMENT_OPTION,
    catalogue,
    colour,
    friendly,
    load,
    note_environment,
    note_unconfined,
    overrides_checked,
)
from autograder.cli.progress import batch_progress
from autograder.course.batch import Batch, BatchError, Shard, assignment_for
from autograder.course.changes import (
    FORMATS,
    ChangesError,
    compare as compare_batches,
    rehearsal,
    render_comparison,
    write_comparison,
)
from autograder.course.gradebook import waiting
from autograder.course.lms import EXPORTERS, ExportError, export_grades, load_grades
from autograder.course.lms.grades import count
from autograder.course.merge import MergeError, merge_shards
from autograder.course.overrides import FILE
from autograder.course.review import ReviewError, ask_in_terminal, batch_origin, items, walk
from autograder.grading.pipeline import default_jobs
from autograder.report.safetext import one_line, printable
from autograder.sandbox import confinement_gaps, hidden_too
from autograder.storage import write_atomically


def note_waiting(out: Path, rows, unmatched) -> None:
    """Tell the TA, on stderr, what the batch leaves to a person: review items, stale
    decisions, late penalties to decide, decisions that name no submission."""
    for line in waiting(rows, unmatched):
        click.echo(f"note: {one_line(line)}", err=True)
    if rows and waiting(rows, ()):
        click.echo(f"note: decide them with `graspgrade review {printable(str(out))}`",
                   err=True)


def _shard(ctx: click.Context, param: click.Parameter, value: str | None) -> Shard | None:
    try:
        return None if value is None else Shard.parse(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@click.command()
@click.argument("outs", metavar="OUT1 ... OUTn", nargs=-1, required=True,
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for the merged batch (not one of the shards').")
@friendly
def merge(outs: tuple[Path, ...], out: Path) -> None:
    """Merge the OUTs of a batch's shards into one OUT (for TAs).

    Give the OUT of every shard of `graspgrade batch FOLDER --out OUT_K --shard K/N`.  OUT
    gets the gradebook.csv, grades.json, reports, feedback and summary one batch of all of
    FOLDER on one machine writes, byte for byte, and is a batch's OUT like any other:
    review it, export it, or grade FOLDER into it again.  The merge refuses shards of other
    downloads, assignments, graspgrade versions or decisions (overrides.toml), a shard
    given twice or missing, and a shard that has not finished (run it again: it grades only
    what is left).  Decisions recorded in OUT later are applied by `review` there; for
    shards to apply them too, copy OUT/overrides.toml into every shard's OUT.
    """
    try:
        with overrides_checked():
            merged = merge_shards(list(outs), out)
    except MergeError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"{count(merged.submissions, 'submission')} from {merged.shards} shards -> "
               f"{out / 'gradebook.csv'}, {out / 'summary.html'}")


class _Batch(click.Command):
    """``batch FOLDER ...``, and ``batch merge OUT1 ... OUTn --out OUT``: the merge as a
    word after ``batch``, with a FOLDER anywhere else (a folder named ``merge`` is
    ``./merge``)."""

    def make_context(self, info_name, args, parent=None, **extra):
        if args[:1] == ["merge"]:
            return merge.make_context(f"{info_name} merge", args[1:], parent=parent, **extra)
        return super().make_context(info_name, args, parent=parent, **extra)


@click.command(cls=_Batch)
@click.argument("folder", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder for gradebook.csv, summary.html/.md and reports/.")
@click.option("--jobs", type=click.IntRange(1, 256), default=None,
              help="Submissions graded at once (default: all cores).")
@click.option("--force", is_flag=True, help="Regrade everything, changed or not.")
@click.option("--shard", metavar="K/N", default=None, callback=_shard,
              help="Grade only shard K of N (1/N to N/N), a share chosen by a hash of each "
                   "submission's id; merge the N OUTs with `batch merge`.")
@click.option("--dry-run", is_flag=True,
              help="Grade into a scratch copy of OUT and print what would change (see "
                   "`graspgrade compare`); OUT is left as it is.")
@ASSIGNMENT_OPTION
@friendly
def batch(folder: Path, out: Path, jobs: int | None, force: bool, shard: Shard | None,
          dry_run: bool, assignment_path: Path | None) -> None:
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

    With --shard K/N, only the submissions whose ids hash to shard K are graded, and OUT
    (one per shard) covers only them; N machines grade the N shards of one FOLDER, each
    into its own OUT, and `graspgrade batch merge OUT1 ... OUTn --out OUT` makes the one
    batch's OUT of them.  Every shard reads all of FOLDER (for ids, resubmissions and the
    decisions in its OUT/overrides.toml), so give each the same FOLDER and overrides.toml.

    With --dry-run, OUT must hold an earlier batch: FOLDER is graded into a scratch copy of
    it instead (reusing what the change cannot touch) and what would change is printed, as
    `graspgrade compare` prints it; nothing in OUT is written.
    """
    try:
        assignment_path, note = assignment_for(out, assignment_path)
    except BatchError as exc:
        raise click.ClickException(str(exc)) from None
    if note:
        click.echo(f"note: {note}", err=True)
    assignment = load(assignment_path)
    note_environment(assignment)

    def before_grading() -> None:  # (the probe and sympy, which a rerun with nothing new skips)
        note_unconfined(confinement_gaps(assignment.limits))
        catalogue(assignment)  # builds the cache the workers share, and warns the author

    into = rehearse_in(out) if dry_run else out
    with overrides_checked():
        runner = Batch(folder, into, assignment, jobs=jobs or default_jobs(), force=force,
                       assignment_path=assignment_path, shard=shard)
    with batch_progress() as show:
        entries, progress, interrupted = runner.run(show, before_grading)
    if dry_run:
        return show_rehearsal(out, into, progress, interrupted)
    graded = progress.graded
    rows = runner.rows(entries)
    failed = sum(bool(row.errors) for row in rows)  # (as the summary counts them)
    click.echo(f"{f'shard {shard}: ' if shard else ''}{count(len(entries), 'submission')}: "
               f"{graded} graded now, {progress.skipped} unchanged, {failed} with errors -> "
               f"{out / 'gradebook.csv'}, {out / 'summary.html'}")
    note_waiting(out, rows, runner.unmatched)
    if interrupted:
        click.echo("interrupted: the gradebook holds every finished submission; run the same "
                   "command again to grade the rest", err=True)
        raise SystemExit(130)


def rehearse_in(out: Path) -> Path:
    """The scratch copy of the batch in ``out`` that ``batch --dry-run`` grades into,
    removed when the command ends."""
    try:
        return click.get_current_context().with_resource(rehearsal(out))
    except ChangesError as exc:
        raise click.ClickException(str(exc)) from None


def show_rehearsal(out: Path, into: Path, progress, interrupted: bool) -> None:
    """Print what the dry run graded into ``into`` would change in ``out``."""
    if interrupted:
        click.echo(f"interrupted: nothing in {printable(str(out))} was changed", err=True)
        raise SystemExit(130)
    reused = "" if progress.graded else (
        "; nothing was graded again (same files, grader, assignment and decisions): "
        "--force grades every submission again")
    click.echo(f"dry run: {progress.graded} graded again, {progress.skipped} reused{reused}; "
               f"nothing in {printable(str(out))} was changed", err=True)
    try:
        found = compare_batches(out, into, new_name="this dry run")
    except ChangesError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(render_comparison(found, "text", color=colour()), nl=False)


@click.command()
@click.argument("old", metavar="OUT_OLD",
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.argument("new", metavar="OUT_NEW",
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--format", "fmt", type=click.Choice(FORMATS), default="text",
              show_default=True, help="What to print.")
@click.option("--out", "dest", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Write DIR/changes.txt, .md, .html and .csv instead of printing.")
@click.pass_context
@friendly
def compare(ctx: click.Context, old: Path, new: Path, fmt: str, dest: Path | None) -> None:
    """Show what changed between two batches of the same download (for instructors and TAs).

    OUT_OLD and OUT_NEW are two `graspgrade batch --out` folders of one download: before and
    after an assignment edit (a tolerance, a mistake, points, partial credit) or a graspgrade
    upgrade.  Lists every submission and question whose verdict, score or mistakes changed,
    with the new feedback as the reason; the totals that moved and the verdicts per
    question; the submissions only one of them has; and what became of each TA decision in
    overrides.toml (one whose files did not change stays applied, and is listed as such).
    The feedback is the staff's, with expected answers: keep the output among staff.
    Batches from different folders that share fewer than half their submissions are
    refused.  `batch --dry-run` shows the same before grading into OUT.
    """
    chosen = ctx.get_parameter_source("fmt") is not click.core.ParameterSource.DEFAULT
    if dest is not None and chosen:
        raise click.UsageError("--out writes every format; --format chooses the one printed")
    try:
        found = compare_batches(old, new)
    except ChangesError as exc:
        raise click.ClickException(str(exc)) from None
    if dest is None:
        click.echo(render_comparison(found, fmt, color=fmt == "text" and colour()), nl=False)
        return
    written = write_comparison(found, dest)
    click.echo(f"{count(len(found.of_kind('changed')), 'submission')} changed, "
               f"{len(found.of_kind('added'))} added, {len(found.of_kind('removed'))} removed"
               f" -> {', '.join(printable(str(p)) for p in written)}")


@click.command()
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
    flags = verdict is not None or score is not None
    if flags and not (submission and questions):
        raise click.UsageError("--verdict and --score record a decision about one question: "
                               "give --submission and --question too")
    if penalty is not None and (not submission or questions or flags):
        raise click.UsageError("--penalty records the late penalty of one submission: give "
                               "--submission, and no --question, --verdict or --score")
    try:
        origin = batch_origin(out)
        assignment = load(origin.assignment)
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
        answers = functools.partial(ask_in_terminal, color=colour(),
                                    max_score=assignment.max_score)
    decided, stopped = walk(out, found, assignment, answers, by, click.echo)
    click.echo(f"{count(len(decided), 'decision')} recorded in {printable(str(out / FILE))}")
    if decided and not no_regrade:
        regrade(out, origin, assignment)
    if stopped is not None:
        raise click.ClickException(str(stopped))


def regrade(out: Path, origin, assignment) -> None:
    """Grade again what the decisions just recorded change, in the batch's own folder
    (``origin``: the batch's :class:`~autograder.course.batch.LastRun`)."""
    folder = origin.folder
    if not folder.is_dir():
        click.echo(f"The batch's folder {printable(str(folder))} is gone: run `graspgrade "
                   f"batch FOLDER --out {printable(str(out))}` to apply them.", err=True)
        return
    with overrides_checked():
        runner = Batch(folder, out, assignment, jobs=default_jobs(),
                       assignment_path=origin.assignment, shard=origin.shard)
    with batch_progress() as show:
        _, progress, _ = runner.run(show)
    again = count(progress.graded, "submission")
    click.echo(f"applied: {again} graded again -> {printable(str(out / 'gradebook.csv'))}")


@click.command()
@click.argument("folder", metavar="OUT", type=click.Path(file_okay=False, path_type=Path))
@click.option("--to", "target", type=click.Choice(list(EXPORTERS)),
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


@click.command()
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
    # (here, not at the top: the Gradescope module renders reports, and so imports sympy,
    # 0.3 s that no other command should spend at start)
    from autograder.course.gradescope import build_package, grade_in_gradescope

    if package is not None:
        members = build_package(package, load(assignment_path))
        click.echo(f"{package}: {', '.join(members)}")
        return
    assignment = load(assignment_path)
    note_unconfined(confinement_gaps(assignment.limits))
    note_environment(assignment)
    results = grade_in_gradescope(root, assignment_path)
    click.echo(f"{results['score']:g} points -> {root / 'results' / 'results.json'}")


@click.command()
@click.option("--package", "package", type=click.Path(file_okay=False, path_type=Path),
              default=None, help="Write the question's files and the image's build context "
                                 "into DIR, and stop.")
@click.option("--image", default=None,
              help="--package: the image the question names (default: "
                   "graspgrade-ASSIGNMENT:VERSION; give your registry's).")
@click.option("--timeout", type=click.IntRange(1, 600), default=120, show_default=True,
              help="--package: PrairieLearn's time limit for one grading job, in seconds.")
@click.option("--root", type=click.Path(file_okay=False, path_type=Path),
              default=Path("/grade"), show_default=True,
              envvar="GRASPGRADE_PRAIRIELEARN_ROOT",
              help="The job's folder (student/, tests/, data/; results/ is written); also "
                   "$GRASPGRADE_PRAIRIELEARN_ROOT.")
@ASSIGNMENT_OPTION
@friendly
def prairielearn(package: Path | None, image: str | None, timeout: int, root: Path,
                 assignment_path: Path | None) -> None:
    """PrairieLearn: the external grader's entrypoint, or the files a course needs.

    Without --package (as the image runs it in a grading job): grade ROOT/student against
    the assignment in ROOT/tests (or --assignment) and write ROOT/results/results.json:
    a score in [0, 1], one test per question in the student view, the student's plots, at
    most 1 MB.  A hand-in of which nothing can be read is not gradable (no attempt lost); a
    question the grader cannot decide waits for manual grading, and says so.  results.json
    is written even if grading fails.

    With --package DIR: write DIR/question/info.json (externalGradingOptions: the image, its
    entrypoint, the timeout, no network) and DIR/question/tests/ (the assignment),
    DIR/assessment-question.json (auto and manual points), and DIR/image/, the image's
    build context (Dockerfile, a wheel of this graspgrade, the assignment).
    """
    # (here, not at the top: grading imports sympy, 0.3 s no other command should spend)
    from autograder.course.prairielearn import (
        build_package,
        grade_in_prairielearn,
        hidden_paths,
        question_assignment,
    )

    if package is not None:
        members = build_package(package, load(assignment_path), image, timeout)
        click.echo(f"{package}: {count(len(members), 'file')} "
                   f"(question/, assessment-question.json, image/, README.md)")
        return
    assignment_path = assignment_path or question_assignment(root)
    with hidden_too(hidden_paths(root)):
        try:
            assignment = load(assignment_path)
        except click.ClickException as exc:  # (results.json is still owed: it says why)
            click.echo(f"error: {exc.message}", err=True)
        else:
            note_unconfined(confinement_gaps(assignment.limits))
            note_environment(assignment)
        results = grade_in_prairielearn(root, assignment_path)
    click.echo(f"score {results['score']:g}" + ("" if results["gradable"] else
                                                 " (not gradable)")
               + f" -> {root / 'results' / 'results.json'}")
