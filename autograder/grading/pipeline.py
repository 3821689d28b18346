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

from autograder.authoring.assignment import Assignment
from autograder.sandbox import SYMPY_IMPORT, ForkServerAddress, capture, collect, start_runs

if TYPE_CHECKING:
    from autograder.authoring.catalogue import Expected
    from autograder.judging.judge import Judgements
    from autograder.sandbox import Capture
    from autograder.grading.score import Report


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def grade(path: Path, assignment: Assignment, *, reveal: bool = False,
          expected: "Expected | None" = None, jobs: int | None = None,
          fork_server: ForkServerAddress | None = None,
          key: Path | None = None) -> "Report":
    """Grade the submission at ``path`` (a .py, an .ipynb, a folder or a .zip).

    ``fork_server`` (batches) forks the scripts' processes from a prepared server.  With the
    file of a sealed ``key`` (the student kit) the answers are compared by hash, never
    revealed; a key that cannot be used raises :class:`autograder.judging.key.KeyDamaged`.
    """
    jobs = jobs or default_jobs()
    submission = collect(path)
    try:
        with ThreadPoolExecutor(jobs) as pool:
            futures = start_runs(submission, assignment.limits, pool, jobs,
                                 {q.id for q in assignment.questions}, fork_server)
            # while the children run: the stages that need sympy, and the reference cache
            table = _judgements(assignment, expected, key)
            captured = capture(submission, futures)
    finally:
        submission.close()
    return judged(captured, assignment, table, reveal=reveal and key is None)


def judged(captured: "Capture", assignment: Assignment, table: "Judgements", *,
           reveal: bool = False) -> "Report":
    """The stages after the run: bind, judge and score one capture against ``table``."""
    from autograder.grading.bind import bind
    from autograder.grading.score import judge_all, score

    answers = bind(captured, assignment, table)
    return score(answers, judge_all(answers, assignment, table), assignment, table,
                 reveal=reveal)


def _judgements(assignment: Assignment, expected: "Expected | None",
                key: Path | None) -> "Judgements":
    """The table to judge against (loaded while the runs run); its modules import sympy,
    which the runs' values are decoded with only once it is wholly imported (the lock)."""
    with SYMPY_IMPORT:
        if key is not None:
            from autograder.judging.key import SealedJudgements, SealedKey

            return SealedJudgements(assignment, SealedKey.load(key, assignment))
        from autograder.authoring.catalogue import load_expected
        from autograder.judging.judge import Judgements

    return Judgements(assignment, expected or load_expected(assignment))
