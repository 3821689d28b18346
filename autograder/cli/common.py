"""What the ``graspgrade`` commands share: the assignment and submission options, loading an
assignment, turning failures into one line, and the notes on stderr."""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from assignment import DEFAULT, KIT, bundled
from autograder import quiet_libraries
from autograder.authoring.assignment import (
    Assignment,
    AssignmentError,
    find_assignment,
    load_assignment,
)
from autograder.course.overrides import OverrideError
from autograder.report.safetext import printable

if TYPE_CHECKING:
    from autograder.authoring.catalogue import Catalogue


def _assignment_path(ctx: click.Context, param: click.Parameter, value: str | None
                     ) -> Path | None:
    try:
        return None if value is None else find_assignment(value)
    except AssignmentError as exc:
        raise click.BadParameter(str(exc)) from None


def _assignment_help() -> str:
    return ("The assignment: an assignment.toml, a folder holding one, or a bundled one by "
            f"name ({', '.join(bundled())}; default: {DEFAULT}).")


ASSIGNMENT_OPTION = click.option(
    "--assignment", "assignment_path", metavar="TOML|FOLDER|NAME", default=None,
    callback=_assignment_path, help=_assignment_help())


def load(assignment_path: Path | None):
    try:
        return load_assignment(assignment_path, sealed=KIT)
    except AssignmentError as exc:
        raise click.ClickException(str(exc)) from None


def friendly(command):
    """Turn any unexpected failure into one line instead of a traceback (GRASPGRADE_DEBUG=1
    shows the traceback), and make every error's message printable."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        quiet_libraries()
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
def overrides_checked():
    """A mistake in overrides.toml (or a decision that would make one) is the TA's to fix:
    one line saying where, not an internal error."""
    try:
        yield
    except OverrideError as exc:
        raise click.ClickException(str(exc)) from None


SUBMISSION = click.argument("path", type=click.Path(exists=True, path_type=Path))


def note_unconfined(gaps: tuple[str, ...], *, own: bool = False) -> None:
    """Say, on stderr, which protections the sandbox could not apply here (found by the
    grader's probe, never reported by student code; printable characters only): to a TA,
    or (``own``) to a student checking their own code on their own machine."""
    shown = "; ".join("".join(c for c in gap if c.isprintable()) for gap in gaps)
    if shown and own:
        click.echo(f"note: your code ran without: {shown}. It is your own code on your own "
                   "machine, so that is fine here; the course's grader applies every limit.",
                   err=True)
    elif shown:
        click.echo(f"note: student code ran without: {shown}. See docs/threat-model.md.",
                   err=True)


def note_environment(assignment: Assignment, *, own: bool = False) -> None:
    """Say, on stderr, which of the assignment's packages this Python lacks, and how to
    install them: student code that imports one fails without it."""
    missing = [p for p in assignment.environment.packages
               if importlib.util.find_spec(p.module) is None]
    if not missing:
        return
    names = ", ".join(p.module for p in missing)
    command = "pip install " + " ".join(shlex.quote(p.requirement) for p in missing)
    whose = "your code" if own else "student code"
    click.echo(f"note: {assignment.id} lets {whose} import {names}, which this Python does "
               f"not have, so importing them fails here: {command}", err=True)


def colour() -> bool:
    return sys.stdout.isatty() and "NO_COLOR" not in os.environ


def catalogue(assignment: Assignment) -> Catalogue:
    """The assignment's reference answers, with its authoring warnings on stderr.  (The
    catalogue imports sympy, 0.3 s that no command should spend at start: imported here.)"""
    from autograder.authoring.catalogue import load_catalogue

    try:
        expected = load_catalogue(assignment)
    except AssignmentError as exc:
        raise click.ClickException(str(exc)) from None
    for warning in expected.warnings:
        click.echo(f"warning: {warning}", err=True)
    return expected
