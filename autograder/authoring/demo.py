"""`graspgrade demo`: grade an assignment's sample submissions and summarise them."""

from __future__ import annotations

import tempfile
from pathlib import Path

from autograder.authoring.assignment import Assignment
from autograder.authoring.catalogue import load_catalogue
from autograder.authoring.handout import write_version
from autograder.authoring.masters import HandoutError, default_masters, load_spec
from autograder.grading.pipeline import grade
from autograder.report.render import render, write_reports
from autograder.sandbox import ForkServers, may_hold_notebooks


class DemoError(ValueError):
    """The assignment has nothing to demonstrate with."""


def samples_dir(assignment: Assignment) -> Path:
    """An assignment's sample submissions: the samples/ folder beside its assignment.toml."""
    return assignment.source.parent / "samples"


def run_demo(out: Path, assignment: Assignment, *, color: bool = False,
             samples: Path | None = None) -> str:
    """Grade every sample (those in ``samples``, else the assignment's own), and the
    handout's unmodified starters (when the assignment has a handout) as a student who
    changed nothing; write each report into ``out`` and return the one-screen summary."""
    folder = samples or samples_dir(assignment)
    if not folder.is_dir():
        raise DemoError(f"{assignment.id} has no sample submissions (no {folder}); name a "
                        "folder of them with --samples")
    expected = load_catalogue(assignment)
    reports = []
    with tempfile.TemporaryDirectory(prefix="graspgrade-demo-") as scratch:
        samples = sorted(p for p in folder.iterdir() if not p.name.startswith((".", "_")))
        if (default_masters(assignment) / "handout.toml").is_file():
            starters = Path(scratch) / "unmodified_starters"
            try:
                write_version(load_spec(default_masters(assignment)), "starter", starters)
            except HandoutError as exc:
                raise DemoError(f"the handout's starters cannot be built: {exc}") from None
            samples.append(starters)
        with ForkServers(assignment.limits.packages,
                         notebooks=may_hold_notebooks(samples)) as servers:
            for sample in samples:
                fork_server, kernel_server = servers.addresses()
                report = grade(sample, assignment, reveal=True, catalogue=expected,
                               fork_server=fork_server, kernel_server=kernel_server)
                write_reports(report, out, ("html", "md", "json", "txt"))
                reports.append(report)
    return render("demo/summary.txt.j2", reports=reports, questions=assignment.questions,
                  title=assignment.title, out=out, color=color)
