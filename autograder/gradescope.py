"""Gradescope: the autograder package, and grading inside Gradescope's container.

Inside Gradescope, ``graspgrade gradescope`` grades ``/autograder/submission`` and writes
``/autograder/results/results.json`` in Gradescope's format: one test per question, with
its score, status and feedback, students' printed output hidden.  The file is written even
when grading itself fails, so a student never sees a bare "autograder failed".

``graspgrade gradescope --package OUT.zip`` builds what an instructor uploads: ``setup.sh``,
``run_autograder``, a wheel of this very graspgrade (built from the installed files and
their metadata), so the container grades exactly as here, and the assignment itself: its
folder (the toml, reference modules beside it, handout masters; not its samples), which
``run_autograder`` passes as ``--assignment``.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import io
import json
import zipfile
from pathlib import Path

from autograder import __version__, wheel
from autograder.assignment import Assignment
from autograder.render import render
from autograder.safetext import printable_data
from autograder.sandbox import GRADER_PACKAGES
from autograder.storage import write_atomically



def results_json(report) -> dict:
    """A graded report in Gradescope's results.json format.

    Every text is ``output_format: text``, which Gradescope shows as plain text (no HTML,
    Markdown or ANSI is interpreted), and is made printable like every other output."""
    tests = []
    for number, q in enumerate(report.questions, start=1):
        tests.append({
            "name": f"{q.question.id}: {q.question.title}",
            "number": str(number),
            "score": q.score,
            "max_score": q.question.points,
            "status": "passed" if q.verdict == "correct" else "failed",
            "output": q.feedback,
            "output_format": "text",
            "visibility": "visible",
        })
    errors = "\n".join(f"{e.file}: {e.kind}: {e.message.splitlines()[-1]}" for e in report.errors)
    return printable_data({
        "score": report.score,
        "output": errors or "All your files ran without errors.",
        "output_format": "text",
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    })


def failure_json(message: str, assignment: Assignment | None) -> dict:
    """What Gradescope shows when grading could not run at all."""
    tests = [{"name": f"{q.id}: {q.title}", "score": 0.0, "max_score": q.points,
              "status": "failed", "output": "not graded", "visibility": "visible"}
             for q in (assignment.questions if assignment else ())]
    return printable_data({
        "score": 0.0, "output": "The autograder could not grade this submission: "
                                f"{message}. Please tell your course staff.",
        "output_format": "text", "visibility": "visible", "stdout_visibility": "hidden",
        "tests": tests})


def grade_in_gradescope(root: Path, assignment_path: Path | None = None) -> dict:
    """Grade ``root/submission`` into ``root/results/results.json``; returns what it wrote."""
    assignment = None
    try:
        from autograder.assignment import load_assignment
        from autograder.pipeline import grade

        assignment = load_assignment(assignment_path)
        submission = root / "submission"
        if not submission.is_dir() or not any(submission.iterdir()):
            raise FileNotFoundError("the submission is empty")
        results = results_json(grade(submission, assignment, reveal=False))
    except Exception as exc:  # results.json is owed whatever happened
        results = failure_json(f"{type(exc).__name__}: {exc}", assignment)
    write_atomically(root / "results" / "results.json", json.dumps(results, indent=2))
    return results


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


PACKED_FOLDER = "assignment"
"""Where the assignment's folder sits in the package (and in /autograder/source)."""


def assignment_files(assignment: Assignment) -> dict[str, bytes]:
    """The files of the assignment's folder that grading needs, by their path in the
    package: everything but samples, caches and hidden files."""
    folder = assignment.source.parent
    files = {}
    for path in sorted(folder.rglob("*")):
        parts = path.relative_to(folder).parts
        if (path.is_file() and parts[0] != "samples" and "__pycache__" not in parts
                and not any(p.startswith(".") for p in parts)):
            files[f"{PACKED_FOLDER}/{'/'.join(parts)}"] = path.read_bytes()
    return files


def build_package(out: Path, assignment: Assignment) -> list[str]:
    """Write the Gradescope autograder zip for ``assignment`` to ``out``; returns its
    members."""
    wheel_name, wheel = build_wheel()
    toml = f"{PACKED_FOLDER}/{assignment.source.name}"
    members = {
        "setup.sh": render("gradescope/setup.sh.j2", wheel=wheel_name, assignment=toml,
                           packages=GRADER_PACKAGES).encode(),
        "run_autograder": render("gradescope/run_autograder.j2", assignment=toml).encode(),
        wheel_name: wheel,
        **assignment_files(assignment),
    }
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as package:
        for name, data in members.items():
            entry = zipfile.ZipInfo(name)
            entry.external_attr = (0o755 if not name.endswith(".whl") else 0o644) << 16
            entry.compress_type = zipfile.ZIP_DEFLATED
            package.writestr(entry, data)
    write_atomically(out, buffer.getvalue())
    return list(members)
