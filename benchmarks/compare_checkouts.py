"""Grade every fixture and sample with two checkouts of graspgrade, side by side, and say
where they differ: the check that a change of the grader's insides changed no verdict.

    python benchmarks/compare_checkouts.py OLD_CHECKOUT [NEW_CHECKOUT] [--jobs N]

Each checkout grades each hand-in with its own ``python -m autograder.cli grade --format
json`` (``PYTHONPATH`` set to the checkout; the Python running this script, with graspgrade's
dependencies, runs both), with a reference cache of its own.  Per question it compares the
verdict, the score, the mistake codes and the first wrong step (step, name, file, entries),
and reports the counts; with ``--feedback`` the feedback sentences too.  Exit status 1 when
anything differs.  NEW_CHECKOUT defaults to this one.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
GROUPS = ("admin", "broken", "correct", "course", "mistakes", "notebooks")


def corpus(root: Path) -> list[tuple[str, str]]:
    """(hand-in relative to the checkout, assignment) for every fixture and sample."""
    found = [(f"tests/fixtures/{group}/{entry.name}", "week3") for group in GROUPS
             for entry in sorted((root / "tests" / "fixtures" / group).iterdir())]
    for week in ("week3", "week4", "week5"):
        samples = root / "assignment" / week / "samples"
        if samples.is_dir():
            found += [(f"assignment/{week}/samples/{e.name}", week)
                      for e in sorted(samples.iterdir())]
    return found


def grade(checkout: Path, cache: str, hand_in: str, assignment: str) -> dict | str:
    """The checkout's JSON report of one hand-in, or what went wrong."""
    env = {**os.environ, "PYTHONPATH": str(checkout), "GRASPGRADE_CACHE": cache}
    done = subprocess.run([sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
                           "--assignment", assignment, str(checkout / hand_in)],
                          capture_output=True, text=True, env=env, cwd=checkout, timeout=900)
    if done.returncode != 0:
        return f"exit {done.returncode}: {done.stderr.strip()[-500:]}"
    return json.loads(done.stdout)


def summary(report: dict | str, feedback: bool) -> dict:
    """What must not change, per question."""
    if isinstance(report, str):
        return {"failed": report}
    found = {"score": report["score"], "max_score": report["max_score"],
             "errors": sorted((e["file"], e["kind"]) for e in report["errors"])}
    for q in report["questions"]:
        step = q.get("first_wrong_step")
        found[q["id"]] = {
            "verdict": q["verdict"], "score": q["score"], "mistakes": q["mistakes"],
            "first_wrong_step": step and {k: step[k] for k in ("step", "name", "file",
                                                                "entries")},
            **({"feedback": q["feedback"]} if feedback else {})}
    return found


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path, nargs="?", default=HERE)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--feedback", action="store_true",
                        help="also compare each question's feedback sentences")
    args = parser.parse_args()
    old, new = args.old.resolve(), args.new.resolve()
    jobs = [job for job in corpus(new) if (old / job[0]).exists()]
    caches = {old: tempfile.mkdtemp(prefix="graspgrade-old-cache-"),
              new: tempfile.mkdtemp(prefix="graspgrade-new-cache-")}
    for checkout in (old, new):  # each builds its reference cache once, before the runs
        grade(checkout, caches[checkout], *jobs[0])
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda job: (job, *(summary(grade(c, caches[c], *job),
                                                             args.feedback)
                                                     for c in (old, new))), jobs))
    differing = 0
    questions = same_questions = 0
    for (hand_in, assignment), before, after in results:
        ids = [k for k in before if k.startswith("Q")] if "failed" not in before else []
        questions += len(ids)
        same_questions += sum(before.get(k) == after.get(k) for k in ids)
        if before != after:
            differing += 1
            print(f"DIFFERS {assignment} {hand_in}")
            for key in sorted(set(before) | set(after)):
                if before.get(key) != after.get(key):
                    print(f"  {key}: {before.get(key)!r}\n  {' ' * len(key)}  -> "
                          f"{after.get(key)!r}")
    print(f"{len(results)} hand-ins, {len(results) - differing} graded alike by both "
          f"checkouts; {same_questions} of {questions} questions alike (verdict, score, "
          f"mistakes, first wrong step{', feedback' if args.feedback else ''})")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
