"""The pipeline, end to end: run → bind → judge → score (render is the caller's choice).

The children are started before the reference cache is loaded, so a submission's scripts
import sympy in their processes while the grader imports it and loads the cache in its own.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from autograder.assignment import Assignment
from autograder.bind import bind
from autograder.expected import Expected, load_expected
from autograder.run import capture, collect, start_runs
from autograder.score import Report, judge_all, score


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def grade(path: Path, assignment: Assignment, *, reveal: bool = False,
          expected: Expected | None = None, jobs: int | None = None) -> Report:
    """Grade the submission at ``path`` (a .py, a folder or a .zip)."""
    submission = collect(path)
    try:
        with ThreadPoolExecutor(jobs or default_jobs()) as pool:
            futures = start_runs(submission, assignment.limits, pool)
            expected = expected or load_expected(assignment)
            captured = capture(submission, futures)
    finally:
        submission.close()
    answers = bind(captured, assignment, expected)
    return score(answers, judge_all(answers, assignment, expected), assignment, expected,
                 reveal=reveal)
