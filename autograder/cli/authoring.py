"""The commands of an assignment's author and instructor: ``handout``, ``kit``,
``reference`` and ``demo``.

Each imports its module when it runs, not at the top: they all compute or print answers, and
so import sympy, 0.3 s that no other command should spend at start.
"""

from __future__ import annotations

from pathlib import Path

import click

from autograder.cli.common import ASSIGNMENT_OPTION, catalogue, colour, friendly, load
from autograder.report.safetext import printable


@click.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Folder to write the handout into: what students get, as it is.")
@click.option("--solutions", metavar="[DIR]", is_flag=False, flag_value="", default=None,
              help="Also write the completed scripts and notebook, into DIR (alone: "
                   "OUT-solutions/ beside OUT). Never inside OUT, nor around it.")
@click.option("--masters", type=click.Path(exists=True, file_okay=False, path_type=Path),
              default=None, help="A folder of master files with its handout.toml (default: "
                                 "the handout/ folder beside the assignment.toml).")
@ASSIGNMENT_OPTION
@friendly
def handout(out: Path, solutions: str | None, masters: Path | None,
            assignment_path: Path | None) -> None:
    """Generate the students' starter files and the handout (for instructors).

    Writes the starter scripts and notebook (a section per question), handout.md/.html and
    the student kit into OUT, the folder to hand out; with --solutions also the completed
    versions, into a folder apart (week3/ gets week3-solutions/ beside it), so that OUT can
    be zipped as it is.  Everything is built from master files with solution markers and
    graded first, as handout.toml's [expect] says: the solutions must score full marks and
    the unmodified starters must be recognised as the mistakes it names, or nothing is
    written.
    """
    from autograder.authoring.handout import generate, solutions_beside
    from autograder.authoring.masters import HandoutError

    try:
        folder = None if solutions is None else Path(solutions) if solutions else \
            solutions_beside(out)
        assignment = load(assignment_path)
        catalogue(assignment)
        written = generate(out, assignment, solutions=folder, masters=masters)
    except HandoutError as exc:
        raise click.ClickException(str(exc)) from None
    for path in written:
        click.echo(str(path))
    click.echo(f"for students: {printable(str(out))} (hand it out as it is)")
    if folder is not None:
        click.echo(f"solutions, for staff only: {printable(str(folder))}")


@click.command()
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
    not print one (see docs/threat-model.md, 'The sealed key').
    """
    from autograder.authoring.kit import build_kit

    assignment = load(assignment_path)
    catalogue(assignment)  # (its warnings)
    path = build_kit(out, assignment)
    size = path.stat().st_size
    click.echo(f"student kit -> {printable(str(path))} ({size / 1024:.0f} KB)")
    click.echo(f"students install it with:  pip install {printable(path.name)}")


@click.command()
@click.option("--format", "fmt", type=click.Choice(["text", "latex", "json"]), default="text",
              show_default=True)
@ASSIGNMENT_OPTION
@friendly
def reference(fmt: str, assignment_path: Path | None) -> None:
    """Print every reference answer of the assignment (for instructors).

    The answers are computed by the assignment's reference functions, not typed in, and
    cached on disk (see GRASPGRADE_CACHE in docs/authoring.md).  Mistakes the assignment declares
    but no reference computation can show are listed on stderr.
    """
    from autograder.authoring.answer_sheet import reference_listing

    assignment = load(assignment_path)
    expected = catalogue(assignment)
    click.echo(reference_listing(assignment, expected, fmt), nl=False)


@click.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("graspgrade-demo"), show_default=True,
              help="Folder for the sample reports.")
@click.option("--samples", type=click.Path(exists=True, file_okay=False, path_type=Path),
              default=None, help="A folder of sample submissions (default: the samples/ "
                                 "folder beside the assignment.toml).")
@ASSIGNMENT_OPTION
@friendly
def demo(out: Path, samples: Path | None, assignment_path: Path | None) -> None:
    """Grade an assignment's sample submissions and write their reports to OUT.

    The samples (the samples/ folder beside the assignment.toml, or --samples) include right
    answers in several styles and the typical mistakes, and the handout's unmodified
    starters are graded too; each gets an .html, .md, .json and .txt report.
    """
    from autograder.authoring.demo import DemoError, run_demo

    try:
        click.echo(run_demo(out, load(assignment_path), color=colour(), samples=samples),
                   nl=False)
    except DemoError as exc:
        raise click.ClickException(str(exc)) from None
