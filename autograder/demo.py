"""`graspgrade demo`: grade the bundled sample submissions and summarise them."""

from __future__ import annotations

import tempfile
from importlib import resources
from pathlib import Path

from autograder.assignment import load_assignment
from autograder.expected import load_expected
from autograder.handout import default_masters, load_spec, write_version
from autograder.pipeline import grade
from autograder.render import render, write_reports

def samples_dir() -> Path:
    return Path(str(resources.files("assignment") / "week3" / "samples"))


def run_demo(out: Path, *, color: bool = False) -> str:
    """Grade every sample, and the handout's unmodified starters as a student who changed
    nothing; write each report into ``out`` and return the one-screen summary."""
    assignment = load_assignment()
    expected = load_expected(assignment)
    reports = []
    with tempfile.TemporaryDirectory(prefix="graspgrade-demo-") as scratch:
        starters = Path(scratch) / "unmodified_starters"
        write_version(load_spec(default_masters()), "starter", starters)
        samples = sorted(p for p in samples_dir().iterdir() if not p.name.startswith((".", "_")))
        for sample in [*samples, starters]:
            report = grade(sample, assignment, reveal=True, expected=expected)
            write_reports(report, out, ("html", "md", "json", "txt"))
            reports.append(report)
    return render("demo/summary.txt.j2", reports=reports, questions=assignment.questions,
                  out=out, color=color)
