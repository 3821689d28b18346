"""What the external graders (Gradescope's and PrairieLearn's) share: a hand-in's questions
in the student view, one entry each, with the parts that wait for a person; a wheel of this
very graspgrade; the assignment's files, as a package carries them; and the grading image's
Dockerfile (``templates/image/Dockerfile.j2``; ``deploy/Dockerfile`` is its rendering for a
checkout of this repository).

:mod:`autograder.course.gradescope` and :mod:`autograder.course.prairielearn` each turn
these into their platform's results.json and package.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from autograder import __version__
from autograder.authoring import wheel
from autograder.authoring.assignment import Assignment, Question
from autograder.report.render import render
from autograder.sandbox import GRADER_PACKAGES

if TYPE_CHECKING:
    from autograder.report.model import PartResult, QuestionResult, Report


@dataclass(frozen=True)
class Graded:
    """One question of the student view as an external grader reports it: its result, the
    parts that wait for a person (left needs-review and not decided), the points it counts
    now, and the text the student is shown of it (what ``graspgrade check`` shows)."""

    result: "QuestionResult"
    pending: tuple["PartResult", ...]
    score: float
    text: str

    @property
    def question(self) -> Question:
        return self.result.question


def graded_questions(view: "Report", assignment: Assignment) -> list[Graded]:
    """Each question of the student view ``view``.  A question waiting for a person counts,
    for now, what the assignment's ``needs_review_points`` says of the parts that wait: none
    of their points (``"zero"``) or all (``"full"``)."""
    found = []
    for q in view.questions:
        waiting = q.pending
        score = round(q.score + (sum(p.part.points for p in waiting)
                                 if waiting and assignment.needs_review_points == "full"
                                 else 0.0), 6)
        text = render("external/question.txt.j2", q=q, report=view, pending=bool(waiting),
                      score=score).strip()
        found.append(Graded(q, waiting, score, text))
    return found


def bonus_label(question: Question) -> str:
    """What a bonus question's name adds: its points are extra credit."""
    return f" (bonus, up to {question.points:g} points)" if question.bonus else ""


def _wheel_files() -> dict[str, bytes]:
    """Every file of the installed graspgrade, as it would sit in a wheel."""
    files: dict[str, bytes] = {}
    for package in GRADER_PACKAGES:
        base = Path(importlib.import_module(package).__file__).parent
        for path in sorted(base.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                files[f"{package}/{path.relative_to(base).as_posix()}"] = path.read_bytes()
    return files


def build_wheel() -> tuple[str, bytes]:
    """A py3-none-any wheel of the installed graspgrade: its files, metadata and entry point."""
    dist = importlib.metadata.distribution("graspgrade")
    return wheel.wheel_name("graspgrade", __version__), wheel.build(
        "graspgrade", __version__, _wheel_files(), dist.read_text("METADATA") or "",
        dist.read_text("entry_points.txt") or "")


def assignment_files(assignment: Assignment, folder: str) -> dict[str, bytes]:
    """The files of the assignment's folder that grading needs, by their path under
    ``folder`` in a package: everything but samples, caches and hidden files."""
    home = assignment.source.parent
    files = {}
    for path in sorted(home.rglob("*")):
        parts = path.relative_to(home).parts
        if (path.is_file() and parts[0] != "samples" and "__pycache__" not in parts
                and not any(p.startswith(".") for p in parts)):
            files[f"{folder}/{'/'.join(parts)}"] = path.read_bytes()
    return files


IMAGE_COMMAND = "/opt/graspgrade/venv/bin/graspgrade"
"""The image's entrypoint: graspgrade's command, in the image's own virtual environment."""
IMAGE_ASSIGNMENT = "/opt/graspgrade/assignment"
"""Where the image keeps the assignment it was built for (its answers cached beside it)."""


def dockerfile(assignment: Assignment, *, source: str, install: str, folder: str,
               generated: bool) -> str:
    """The grading image's Dockerfile for ``assignment``: it copies ``source`` (the build
    context's graspgrade: ``.`` for a checkout, or a wheel) and the assignment's ``folder``
    in the context, installs ``install`` (of what was copied) and the packages the
    assignment declares, caches the reference answers, and runs as an unprivileged user."""
    requirements = [shlex.quote(r) for r in dict.fromkeys(assignment.environment.requirements)]
    return render("image/Dockerfile.j2", source=source, install=install, assignment=folder,
                  toml=assignment.source.name, requirements=requirements,
                  packages=GRADER_PACKAGES, generated=generated)
