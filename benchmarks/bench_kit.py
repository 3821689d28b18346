"""The student kit, measured as a student gets it (needs PyPI for the kit's dependencies).

    python benchmarks/bench_kit.py [--rounds N] [--assignment week3]

Prints:
- the kit's build time and wheel size;
- its install time into a fresh venv with `pip install --no-cache-dir` (dependencies from
  PyPI, as on a student's first install), and the size installed;
- `graspgrade check` of the same submissions with the kit and with the full graspgrade,
  run in pairs, kit first and full first by turns, so that both see the same machine:
  median seconds, and the median over the pairs of the kit's seconds over the full
  grader's and of its computing time (user + system) over theirs.  A pair's two runs see
  the same phase of a shared machine, whose load moves a one-second command by a tenth
  from one minute to the next.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUBMISSIONS = {"week3": ["assignment/week3/samples/dave_paper_notation.py",
                         "assignment/week3/samples/alice", "tests/fixtures/course/jq2_sign_slip"],
               "week5": ["assignment/week5/samples/ana",
                         "assignment/week5/samples/chloe.ipynb"]}


def timed(command: list[str]) -> tuple[float, float]:
    """Seconds ``command`` took, and the computing time (user + system) it used."""
    before, start = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, timeout=600)
    wall, after = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def medians(runs: list[tuple[float, float]]) -> tuple[float, float]:
    """The median seconds and the median computing time of ``timed`` runs."""
    seconds, computing = zip(*runs)
    return statistics.median(seconds), statistics.median(computing)


def folder_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 2**20


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--assignment", default="week3", choices=sorted(SUBMISSIONS))
    args = parser.parse_args()
    full = Path(sys.executable).with_name("graspgrade")
    with tempfile.TemporaryDirectory(prefix="bench-kit-") as scratch:
        scratch = Path(scratch)
        built, _ = timed([str(full), "kit", "--out", str(scratch), "--assignment",
                          args.assignment])
        (wheel,) = scratch.glob("*.whl")
        size = wheel.stat().st_size / 1024
        print(f"kit               build {built:6.2f} s    wheel {size:.0f} KB")
        venv = scratch / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        installed, _ = timed([str(venv / "bin" / "pip"), "install", "-q", "--no-cache-dir",
                              str(wheel)])
        print(f"install           {installed:6.2f} s    (pip, fresh venv, no cache; "
              f"{folder_mb(venv / 'lib'):.0f} MB installed)")
        kit = venv / "bin" / "graspgrade"
        for submission in SUBMISSIONS[args.assignment]:
            path = str(ROOT / submission)
            commands = {"kit": [str(kit), "check", path],
                        "full": [str(full), "check", path, "--assignment", args.assignment]}
            runs: dict[str, list[tuple[float, float]]] = {"kit": [], "full": []}
            for round_ in range(args.rounds):  # by turns, so that neither always goes second
                for side in ("kit", "full") if round_ % 2 == 0 else ("full", "kit"):
                    runs[side].append(timed(commands[side]))
            (k, _), (f, _) = medians(runs["kit"]), medians(runs["full"])
            ratio, ratio_cpu = medians([(a / b, a_cpu / b_cpu) for (a, a_cpu), (b, b_cpu)
                                        in zip(runs["kit"], runs["full"])])
            print(f"check {Path(submission).name:<24} kit {k:5.2f} s   full {f:5.2f} s   "
                  f"kit / full {ratio:.2f}   computing time kit / full {ratio_cpu:.2f}")


if __name__ == "__main__":
    main()
