"""The ``graspgrade`` command: parses arguments and hands over to the pipeline's modules."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from autograder import __version__

ASSIGNMENT_OPTION = click.option(
    "--assignment", "assignment_path", type=click.Path(exists=True, dir_okay=False,
                                                        path_type=Path),
    default=None, help="An assignment.toml to grade against (default: the bundled week 3).")


def _load(assignment_path: Path | None):
    from autograder.assignment import AssignmentError, load_assignment

    try:
        return load_assignment(assignment_path)
    except AssignmentError as exc:
        raise click.ClickException(str(exc)) from None


@click.group(context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100})
@click.version_option(__version__, prog_name="graspgrade")
def main() -> None:
    """Autograder for the week-3 grasp-stiffness assignment (Cutkosky & Kao 1989, Example 2,
    and Kim's finger-count analysis).

    \b
    Students:     graspgrade check my_work/        hints before you hand in
    TAs:          graspgrade grade submission.zip  one report
    Instructors:  graspgrade reference             the answers, computed from first principles
                  graspgrade fingers               the finger-count tables
    """


@main.command()
@click.option("--format", "fmt", type=click.Choice(["text", "latex", "json"]), default="text",
              show_default=True)
@ASSIGNMENT_OPTION
def reference(fmt: str, assignment_path: Path | None) -> None:
    """Print every reference answer (Q1-Q5), link length kept general.

    The answers are computed from the two fingers of Example 2, not typed in, and cached on
    disk (see GRASPGRADE_CACHE in the README).
    """
    from autograder.expected import load_expected
    from autograder.listings import reference_listing

    assignment = _load(assignment_path)
    click.echo(reference_listing(assignment, load_expected(assignment), fmt), nl=False)


@main.command()
@click.option("--contact", type=click.Choice(["soft", "hard", "frictionless"]), default="soft",
              show_default=True, help="Contact model of every finger.")
@click.option("--coupling", type=click.Choice(["none", "intra", "inter"]), default="none",
              show_default=True,
              help="Kf diagonal; a full block per finger; fully coupled across fingers.")
@click.option("--max-fingers", type=click.IntRange(2, 50), default=5, show_default=True)
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
def fingers(contact: str, coupling: str, max_fingers: int, fmt: str) -> None:
    """Kim's counting rule: which n x n operational stiffness can k fingers set?

    Rows for 2..MAX_FINGERS fingers and Ko from 2x2 to 6x6: (a) fingertip stiffnesses, (b)
    entries of Ko, (c) = (a) - (b), possible when (c) >= 0.  The text form adds the fewest
    fingers per task and two grasps whose geometry defeats the count.
    """
    from autograder.listings import fingers_listing

    click.echo(fingers_listing(contact, coupling, max_fingers, fmt), nl=False)


if __name__ == "__main__":
    sys.exit(main())
