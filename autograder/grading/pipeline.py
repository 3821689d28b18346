"""The pipeline, end to end, one stage after another:

1. run (:mod:`autograder.sandbox`): every file of the submission in its own sandboxed child;
   what they bound comes back as a :class:`~autograder.sandbox.Capture`;
2. bind (:mod:`autograder.grading.bind`): which value answers which question part;
3. judge (:mod:`autograder.grading.verdicts`): a verdict for every part and question;
4. trace (:mod:`autograder.grading.trace`): where a wrong answer's computation went wrong;
5. score (:mod:`autograder.grading.score`): each question's points;
6. report (:mod:`autograder.report.model`): all of it as one report;
7. render (:mod:`autograder.report.render`): the caller's choice of text, Markdown, HTML,
   JSON.

Binding, judging and tracing all ask one table (:class:`~autograder.judging.judge.
Judgements`), which computes each verdict of a candidate once, within each question's time
budget, against a truth: the reference's values, or the student kit's sealed key.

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
    from autograder.authoring.catalogue import Catalogue
    from autograder.judging.judge import Judgements
    from autograder.report.model import Report
    from autograder.sandbox import Capture


def course_files(assignment: Assignment) -> dict[str, Path]:
    """The assignment's own files to lay out beside a hand-in's, by their path there."""
    folder = assignment.source.parent
    return {name: folder / name for name in assignment.environment.files}


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def grade(path: Path, assignment: Assignment, *, reveal: bool = False,
          catalogue: "Catalogue | None" = None, jobs: int | None = None,
          fork_server: ForkServerAddress | None = None,
          kernel_server: ForkServerAddress | None = None,
          key: Path | None = None) -> "Report":
    """Grade the submission at ``path`` (a .py, an .ipynb, a folder or a .zip).

    ``fork_server`` and ``kernel_server`` (a process grading one hand-in after another:
    :class:`autograder.sandbox.ForkServers`) fork the scripts' processes and the notebooks'
    kernels from prepared servers.  With the file of a sealed ``key`` (the student kit) the
    answers are compared by hash, never revealed; a key that cannot be used raises
    :class:`autograder.judging.key.KeyDamaged`.
    """
    jobs = jobs or default_jobs()
    submission = collect(path, course_files(assignment))
    try:
        with ThreadPoolExecutor(jobs) as pool:
            futures = start_runs(submission, assignment.limits, pool, jobs,
                                 assignment.headings, fork_server, kernel_server)
            # while the children run: the stages that need sympy, and the reference cache
            table = judgements(assignment, catalogue, key)
            captured = capture(submission, futures)
    finally:
        submission.close()
    return judged(captured, assignment, table, reveal=reveal and key is None)


def judged(captured: "Capture", assignment: Assignment, table: "Judgements", *,
           reveal: bool = False) -> "Report":
    """The stages after the run, in order, on one capture judged through ``table``."""
    # (imported here, not at the top: they import sympy, 0.3 s better spent while the
    # children run; see the module's text)
    from autograder.grading.bind import bind
    from autograder.grading.score import score
    from autograder.grading.trace import trace_all
    from autograder.grading.verdicts import judge
    from autograder.report.model import assemble

    answers = bind(captured, assignment, table)
    verdicts = judge(answers, assignment, table)
    traces = trace_all(answers, verdicts, table)
    points = score(verdicts)
    return assemble(answers, verdicts, traces, points, assignment, table.truth, reveal=reveal)


def judgements(assignment: Assignment, catalogue: "Catalogue | None" = None,
               key: Path | None = None) -> "Judgements":
    """The table to judge against: the reference's answers (``catalogue``, else the cached
    ones), or the sealed ``key``'s.  Its modules import sympy, with which the runs' values
    are decoded only once it is wholly imported (the lock)."""
    with SYMPY_IMPORT:
        from autograder.judging.judge import Judgements

        if key is not None:
            from autograder.judging.key import SealedKey
            from autograder.judging.sealed_truth import SealedTruth

            return Judgements(assignment, SealedTruth(SealedKey.load(key, assignment)))
        from autograder.authoring.catalogue import load_catalogue
        from autograder.judging.reference_truth import ReferenceTruth

    return Judgements(assignment, ReferenceTruth(assignment, catalogue or
                                                 load_catalogue(assignment)))
