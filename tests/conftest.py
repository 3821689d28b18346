"""Shared test setup: a private reference cache, and paths to the fixture submissions."""

import atexit
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

# Every test run builds its own reference cache, so a stale one on the machine cannot hide a
# bug; it goes when the run ends.
os.environ["GRASPGRADE_CACHE"] = tempfile.mkdtemp(prefix="graspgrade-test-cache-")
atexit.register(shutil.rmtree, os.environ["GRASPGRADE_CACHE"], ignore_errors=True)

FIXTURES = Path(__file__).parent / "fixtures"
ADVERSARIAL = Path(__file__).parent / "adversarial"
SAMPLES = Path(__file__).parent.parent / "assignment" / "week3" / "samples"

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
"""Headless Chromium, where the machine has it: tests that open pages in it skip without."""


def chromium_dom(page: Path, profile: Path) -> str:
    """The DOM of the HTML file ``page`` once headless Chromium has loaded it (scripts the
    page may run have run), with a fresh browser profile in the folder ``profile``."""
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", f"--user-data-dir={profile}",
         "--virtual-time-budget=2000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120)
    assert "<html" in result.stdout, result.stderr[-2000:]
    return result.stdout


# The fixtures are student submissions, some hostile: they are run in the sandbox by the
# tests, never imported by pytest's doctest collection.
collect_ignore = ["fixtures", "adversarial"]


@pytest.fixture(scope="session")
def assignment():
    from autograder.assignment import load_assignment

    return load_assignment()


@pytest.fixture(scope="session")
def short_assignment(tmp_path_factory):
    """The week-3 assignment.toml with limits short enough for a hanging submission."""
    folder = tmp_path_factory.mktemp("assignment")
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    text = text.replace("time_limit = 60 ", "time_limit = 3 ").replace(
        "notebook_time_limit = 300", "notebook_time_limit = 30")
    path = folder / "assignment.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def expected(assignment):
    from autograder.expected import load_expected

    return load_expected(assignment)


# ----------------------------------------------------------------------------- a TA's batch

def graspgrade(*args, input=None, code=0, color=False):
    """Run the command line with ``args`` (made strings); assert its exit code."""
    from click.testing import CliRunner

    from autograder.cli import main

    result = CliRunner().invoke(main, [str(a) for a in args], input=input, color=color)
    assert result.exit_code == code, result.output
    return result


def gradebook_rows(out):
    """OUT/gradebook.csv as {submission: row}."""
    import csv
    import io

    text = (out / "gradebook.csv").read_text(encoding="utf-8")
    return {r["submission"]: r for r in csv.DictReader(io.StringIO(text))}


def copy_of_batch(folder, out, into):
    """A private copy of a graded class (its folder and OUT) under ``into``, the batch's
    memory of its folder pointing at the copy: for tests that change either."""
    import json

    shutil.copytree(folder, into / "downloads")
    shutil.copytree(out, into / "out")
    origin = into / "out" / "state" / "batch.json"
    state = json.loads(origin.read_text(encoding="utf-8"))
    state["folder"] = str(into / "downloads")
    origin.write_text(json.dumps(state), encoding="utf-8")
    return into / "downloads", into / "out"
