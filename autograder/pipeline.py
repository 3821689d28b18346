"""The pipeline, end to end: run → bind → judge → score (render is the caller's choice).

Latency matters here: importing sympy takes about 0.3 s, as long again as a short
submission's own run.  So this module imports only the run stage at the top, starts the
children, and imports the sympy-based stages and loads the reference cache while they run.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

from autograder.assignment import Assignment
from autograder.sandbox import SYMPY_IMPORT, ForkServerAddress, capture, collect, start_runs

if TYPE_CHECKING:
    from autograder.expected import Expected
    from autograder.score import Report


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def grade(path: Path, assignment: Assignment, *, reveal: bool = False,
          expected: "Expected | None" = None, jobs: int | None = None,
          fork_server: ForkServerAddress | None = None) -> "Report":
    """Grade the submission at ``path`` (a .py, an .ipynb, a folder or a .zip).

    ``fork_server`` (batches) forks the scripts' processes from a prepared server.
    """
    jobs = jobs or default_jobs()
    submission = collect(path)
    try:
        with ThreadPoolExecutor(jobs) as pool:
            futures = start_runs(submission, assignment.limits, pool, jobs,
                                 {q.id for q in assignment.questions}, fork_server)
            # while the children run: the stages that need sympy, and the reference cache
            with SYMPY_IMPORT:
                from autograder.bind import bind
                from autograder.expected import load_expected
                from autograder.judge import Judgements
                from autograder.score import judge_all, score

            expected = expected or load_expected(assignment)
            captured = capture(submission, futures)
    finally:
        submission.close()
    table = Judgements(assignment, expected)
    answers = bind(captured, assignment, table)
    return score(answers, judge_all(answers, assignment, table), assignment, table,
                 reveal=reveal)
