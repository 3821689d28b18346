"""Batch benchmark: `graspgrade batch` against running the same files one after another.

    python benchmarks/bench_batch.py [--copies N] [--rounds R] [--jobs J]

Builds a class of submissions from the bundled samples and test fixtures (scripts and
notebooks, right and wrong; N copies of each, at least 40 in all), then measures, in one run:
- bare: every script run as `python file.py` and every notebook as
  `jupyter nbconvert --to notebook --execute`, one after another (what a TA would do by hand);
- batch: `graspgrade batch` of the whole folder (fresh output folder, warm reference cache);
  the two alternate, R rounds of each, so that both see the same machine (a shared one
  drifts by a third within minutes): each round's ratio batch / bare, and their median
  (target <= 0.30 on 2 cores), beside the median times;
- rerun: the same batch again with nothing changed (the fastest of three; target <= 0.5 s);
- the computing time (user + system, of the batch and every process it started) per
  submission: what sizing a cluster for a class needs (README, "Scaling out").
"""

from __future__ import annotations

import argparse
import ctypes
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SOURCES = [
    ROOT / "assignment/week3/samples/alice",
    ROOT / "assignment/week3/samples/carol.py",
    ROOT / "assignment/week3/samples/dave_paper_notation.py",
    ROOT / "tests/fixtures/mistakes/one_finger.py",
    ROOT / "tests/fixtures/mistakes/geometric_mistakes.py",
    ROOT / "tests/fixtures/correct/q2_three_springs.py",
    ROOT / "tests/fixtures/notebooks/sections_reuse_names.ipynb",
    ROOT / "tests/fixtures/notebooks/q2_raises.ipynb",
]


def build_class(folder: Path, copies: int) -> list[Path]:
    """Copy every source ``copies`` times; returns the files to run bare."""
    files = []
    for n in range(copies):
        for source in SOURCES:
            target = folder / f"s{n:02d}_{source.stem}{source.suffix}"
            if source.is_dir():
                shutil.copytree(source, target)
                files += sorted(target.glob("*.py"))
            else:
                shutil.copy(source, target)
                files.append(target)
    return files


def timed(command: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False)
    return time.perf_counter() - start


def reap_all() -> None:
    """Wait for every process left to this one (as subreaper, the batch's orphans too)."""
    while True:
        try:
            os.wait()
        except ChildProcessError:
            return


def cpu_of(command: list[str], cwd: Path) -> float:
    """The user + system time of ``command`` and of every process under it, orphans too:
    this process becomes their subreaper (Linux), so their times are added to its own."""
    if ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0) != 0:  # PR_SET_CHILD_SUBREAPER
        return float("nan")
    reap_all()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False)
    reap_all()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=None, help="passed to graspgrade batch")
    args = parser.parse_args()
    nbconvert = Path(sys.executable).parent / "jupyter-nbconvert"
    if not nbconvert.exists():
        sys.exit("needs jupyter-nbconvert beside this python for the bare notebook runs "
                 "(nbconvert comes with graspgrade: pip install -e .)")
    graspgrade = [sys.executable, "-m", "autograder.cli"]
    subprocess.run([*graspgrade, "reference", "--format", "json"], stdout=subprocess.DEVNULL,
                   check=True)  # warm reference cache, as after the first use
    jobs = ["--jobs", str(args.jobs)] if args.jobs else []
    bare_times, batch_times = [], []
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch) / "class"
        folder.mkdir()
        files = build_class(folder, args.copies)
        submissions = len(list(folder.iterdir()))
        out = Path(scratch) / "out"
        for _ in range(args.rounds):
            bare_times.append(sum(timed(
                [str(nbconvert), "--to", "notebook", "--execute", "--stdout", file.name]
                if file.suffix == ".ipynb" else [sys.executable, file.name], file.parent)
                for file in files))
            shutil.rmtree(out, ignore_errors=True)
            batch_times.append(timed([*graspgrade, "batch", str(folder), "--out", str(out),
                                      *jobs], ROOT))
        rerun = min(timed([*graspgrade, "batch", str(folder), "--out", str(out)], ROOT)
                    for _ in range(3))
        cpu = cpu_of([*graspgrade, "batch", str(folder), "--out", str(out), "--force", *jobs],
                     ROOT)
    bare, batch = statistics.median(bare_times), statistics.median(batch_times)
    ratios = [b / a for a, b in zip(bare_times, batch_times)]  # each round's, side by side
    rounds = ", ".join(f"{r:.2f}" for r in ratios)
    print(f"{submissions} submissions ({len(files)} files), {len(os.sched_getaffinity(0))} cores, "
          f"{args.rounds} rounds")
    print(f"bare, one after another   {bare:7.1f} s   (median)")
    print(f"graspgrade batch          {batch:7.1f} s   (median)")
    print(f"ratio batch / bare        {statistics.median(ratios):7.2f}     (median of the rounds' "
          f"{rounds}; target 0.30)")
    print(f"rerun, nothing changed    {rerun:7.2f} s   (target 0.5 s)")
    print(f"computing time (--force)  {cpu:7.1f} s   {cpu / submissions:.2f} s per submission")


if __name__ == "__main__":
    main()
