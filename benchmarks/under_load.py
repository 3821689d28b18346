"""Load benchmark: the same hand-ins graded on a quiet machine and beside CPU hogs.

    python benchmarks/under_load.py [--hogs N] [--only SUBSTRING]

Grades every bundled sample and test fixture once quiet, then again while N processes
(default: twice the cores) spin on the CPU, and prints, in one run, the wall time of each
pass and their ratio, and every hand-in whose verdicts differ (there must be none: budgets
count CPU time, so a busy machine makes grading slower, never different).  Exits 1 if any
verdict differs.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIXTURE_GROUPS = ("admin", "broken", "correct", "course", "mistakes", "notebooks")


def hand_ins() -> list[tuple[Path, str]]:
    """Every fixture submission and bundled sample, with the week it answers."""
    fixtures = ROOT / "tests" / "fixtures"
    found = [(entry, "week3") for group in FIXTURE_GROUPS
             for entry in sorted((fixtures / group).iterdir())]
    return found + [(entry, week) for week in ("week3", "week4", "week5")
                    for entry in sorted((ROOT / "assignment" / week / "samples").iterdir())]


def _spin() -> None:
    while True:
        pass


@contextmanager
def cpu_hogs(count: int) -> Iterator[None]:
    """``count`` processes that do nothing but use the CPU, for the length of the block."""
    context = multiprocessing.get_context("spawn")
    hogs = [context.Process(target=_spin, daemon=True) for _ in range(count)]
    for hog in hogs:
        hog.start()
    try:
        yield
    finally:
        for hog in hogs:
            hog.kill()
            hog.join()


def verdicts(report) -> dict[str, tuple]:
    """What a report decides, question by question: verdict, score, mistakes, and each
    part's status and credit."""
    return {q.question.id: (q.verdict, q.score, q.mistakes,
                            tuple((p.verdict.status, p.verdict.credit) for p in q.parts))
            for q in report.questions}


def grade_all(items: list[tuple[Path, str]]) -> dict[str, dict[str, tuple]]:
    from autograder.authoring.assignment import load_assignment
    from autograder.authoring.catalogue import load_catalogue
    from autograder.grading.pipeline import grade

    weeks = {}
    for _, week in items:
        if week not in weeks:
            assignment = load_assignment(ROOT / "assignment" / week / "assignment.toml")
            weeks[week] = (assignment, load_catalogue(assignment))
    return {f"{week}/{path.name}": verdicts(grade(path, weeks[week][0], reveal=True,
                                                   catalogue=weeks[week][1]))
            for path, week in items}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hogs", type=int, default=2 * (os.cpu_count() or 1))
    parser.add_argument("--only", default="", help="only hand-ins whose name contains this")
    args = parser.parse_args()
    items = [(p, w) for p, w in hand_ins() if args.only in f"{w}/{p.name}"]
    grade_all(items[:1])  # the reference caches, built outside both measurements
    started = time.monotonic()
    quiet = grade_all(items)
    quiet_s = time.monotonic() - started
    with cpu_hogs(args.hogs):
        started = time.monotonic()
        loaded = grade_all(items)
        loaded_s = time.monotonic() - started
    differ = sorted(name for name in quiet if quiet[name] != loaded[name])
    print(f"{len(items)} hand-ins: quiet {quiet_s:.1f} s, beside {args.hogs} CPU hogs "
          f"{loaded_s:.1f} s (ratio {loaded_s / quiet_s:.2f})")
    for name in differ:
        print(f"  verdicts differ: {name}\n    quiet:  {quiet[name]}\n    loaded: {loaded[name]}")
    print("identical verdicts" if not differ else f"{len(differ)} hand-ins differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
