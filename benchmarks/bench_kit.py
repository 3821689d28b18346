"""The student kit, measured as a student gets it (needs PyPI for the kit's dependencies).

    python benchmarks/bench_kit.py [--rounds N] [--assignment week3]

Prints:
- the kit's build time and wheel size;
- its install time into a fresh venv with `pip install --no-cache-dir` (dependencies from
  PyPI, as on a student's first install), and the size installed;
- `graspgrade check` of the same submissions with the kit and with the full graspgrade,
  run alternately so that both see the same machine: median seconds and their ratio.
"""

from __future__ import annotations

import argparse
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


def timed(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, capture_output=True, timeout=600)
    return time.perf_counter() - start


def folder_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file()) / 2**20


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--assignment", default="week3", choices=sorted(SUBMISSIONS))
    args = parser.parse_args()
    full = Path(sys.executable).with_name("graspgrade")
    with tempfile.TemporaryDirectory(prefix="bench-kit-") as scratch:
        scratch = Path(scratch)
        built = timed([str(full), "kit", "--out", str(scratch), "--assignment",
                       args.assignment])
        (wheel,) = scratch.glob("*.whl")
        size = wheel.stat().st_size / 1024
        print(f"kit               build {built:6.2f} s    wheel {size:.0f} KB")
        venv = scratch / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        installed = timed([str(venv / "bin" / "pip"), "install", "-q", "--no-cache-dir",
                           str(wheel)])
        print(f"install           {installed:6.2f} s    (pip, fresh venv, no cache; "
              f"{folder_mb(venv / 'lib'):.0f} MB installed)")
        kit = venv / "bin" / "graspgrade"
        for submission in SUBMISSIONS[args.assignment]:
            path = str(ROOT / submission)
            times: dict[str, list[float]] = {"kit": [], "full": []}
            for _ in range(args.rounds):
                times["kit"].append(timed([str(kit), "check", path]))
                times["full"].append(timed([str(full), "check", path, "--assignment",
                                            args.assignment]))
            k, f = statistics.median(times["kit"]), statistics.median(times["full"])
            print(f"check {Path(submission).name:<24} kit {k:5.2f} s   full {f:5.2f} s   "
                  f"kit / full {k / f:.2f}")


if __name__ == "__main__":
    main()
