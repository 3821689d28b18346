"""Shared test setup: a private reference cache, and paths to the fixture submissions."""

import atexit
import os
import shutil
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

# The fixtures are student submissions, some hostile: they are run in the sandbox by the
# tests, never imported by pytest's doctest collection.
collect_ignore = ["fixtures", "adversarial"]


@pytest.fixture(scope="session")
def assignment():
    from autograder.assignment import load_assignment

    return load_assignment()


@pytest.fixture(scope="session")
def expected(assignment):
    from autograder.expected import load_expected

    return load_expected(assignment)
