"""Grader benchmarks, measured side by side in one run (no timing is asserted in the tests).

    python benchmarks/bench_grader.py [--rounds N]

Prints:
- reference cache: cold build time, and warm load time against the 100 ms budget;
- judge: median time of one 6x6 comparison (target <= 20 ms), right and wrong answers;
- after the run: binding, judging and the step search of a course-style hand-in (the
  scripts' intermediates included), against judging its answers alone;
- grade overhead: wall time of `graspgrade grade` divided by bare `python file.py` of the same
  files, run alternately so that both see the same machine (target <= 1.15);
- confinement: `graspgrade grade` confined against the same with the namespaces refused
  (needs root and capsh);
- notebook: `graspgrade grade` of one notebook against `jupyter nbconvert --to notebook
  --execute` of the same notebook (nbconvert is one of graspgrade's dependencies).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import sympy as sp

from autograder.authoring.assignment import load_assignment
from autograder.authoring.demo import samples_dir
from autograder.authoring.catalogue import load_catalogue
from autograder.judging.judge import Judge, Judgements
from autograder.judging.reference_truth import ReferenceTruth


def median_ms(samples: list[float]) -> float:
    return statistics.median(samples) * 1000


def bench_cache(rounds: int) -> None:
    assignment = load_assignment()
    with tempfile.TemporaryDirectory() as cache:
        start = time.perf_counter()
        load_catalogue(assignment, Path(cache))
        cold = time.perf_counter() - start
        warm = []
        for _ in range(rounds):
            start = time.perf_counter()
            load_catalogue(assignment, Path(cache))
            warm.append(time.perf_counter() - start)
    print(f"reference cache   cold build {cold:6.2f} s    warm load {median_ms(warm):6.1f} ms "
          f"(budget 100 ms: {median_ms(warm) / 100:.2f} of it)")


def bench_judge(rounds: int) -> None:
    assignment = load_assignment()
    expected = load_catalogue(assignment)
    q1 = assignment.question("Q1")
    judge = Judge(assignment, ReferenceTruth(assignment, expected))
    right = expected.answer("Q1", "answer").applyfunc(sp.expand)
    wrong = expected.catalog("Q1", "answer")[0].value  # one finger's term
    for label, value in (("right (expanded)", right), ("wrong (one finger)", wrong)):
        times = []
        for _ in range(rounds):
            start = time.perf_counter()
            judge.judge(value, q1, q1.parts[0])
            times.append(time.perf_counter() - start)
        print(f"judge 6x6         {label:20s} median {median_ms(times):6.1f} ms "
              f"(target 20 ms: {median_ms(times) / 20:.2f} of it)")


def bench_after_run(rounds: int) -> None:
    """Every stage after the run (bind, judge, trace, score, report) of captured course-style
    hand-ins, against judging only their bound answers, alternately (the run itself is not
    timed)."""
    from concurrent.futures import ThreadPoolExecutor

    from autograder.grading.pipeline import judged
    from autograder.sandbox import capture, collect, start_runs

    assignment = load_assignment()
    expected = load_catalogue(assignment)
    course = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "course"
    for name in ("jq2_sign_slip", "complete"):
        submission = collect(course / name)
        try:
            with ThreadPoolExecutor(2) as pool:
                captured = capture(submission, start_runs(submission, assignment.limits, pool,
                                                          2, set(), None))
        finally:
            submission.close()
        truth = ReferenceTruth(assignment, expected)
        report = judged(captured, assignment, Judgements(assignment, truth))
        answers = [(q.question, p.part, p.answer.value) for q in report.questions
                   for p in q.parts if p.answer is not None]
        whole, alone = [], []
        for _ in range(rounds):
            start = time.perf_counter()
            judged(captured, assignment, Judgements(assignment, ReferenceTruth(assignment,
                                                                               expected)))
            whole.append(time.perf_counter() - start)
            start = time.perf_counter()
            judge = Judge(assignment, ReferenceTruth(assignment, expected))
            for question, part, value in answers:
                judge.judge(value, question, part)
            alone.append(time.perf_counter() - start)
        print(f"after the run     {name:20s} bind+judge+steps {median_ms(whole):6.0f} ms / "
              f"judging the answers alone {median_ms(alone):6.0f} ms = "
              f"{statistics.median(whole) / statistics.median(alone):.2f} "
              f"({len(captured.values)} values)")


def _timed(command: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False)
    return time.perf_counter() - start


def bench_overhead(rounds: int) -> None:
    grader = [sys.executable, "-m", "autograder.cli", "grade", "--format", "json"]
    for sample in ("alice", "dave_paper_notation.py"):
        path = samples_dir(load_assignment()) / sample
        files = sorted(path.glob("*.py")) if path.is_dir() else [path]
        bare_runs, grade_runs = [], []
        for _ in range(rounds):  # alternate, so both see the same load on the machine
            bare_runs.append(sum(_timed([sys.executable, f.name], f.parent) for f in files))
            grade_runs.append(_timed([*grader, str(path)], Path.cwd()))
        bare, graded = statistics.median(bare_runs), statistics.median(grade_runs)
        print(f"grade / bare      {sample:20s} {graded:6.2f} s / {bare:6.2f} s = "
              f"{graded / bare:.2f} (target 1.15, {len(files)} file(s))")


def bench_confinement(rounds: int) -> None:
    """`graspgrade grade` confined (namespaces, mounts, own user) against the same command
    in a process without CAP_SYS_ADMIN, where the kernel refuses the namespaces (as in a
    default Docker container), alternately."""
    if os.geteuid() != 0 or shutil.which("capsh") is None:
        print("confinement       skipped: needs root and capsh")
        return
    sample = samples_dir(load_assignment()) / "dave_paper_notation.py"
    command = [sys.executable, "-m", "autograder.cli", "grade", "--format", "json", str(sample)]
    refused = ["capsh", "--drop=cap_sys_admin", "--", "-c", " ".join(command)]
    confined, plain = [], []
    for _ in range(rounds):
        confined.append(_timed(command, Path.cwd()))
        plain.append(_timed(refused, Path.cwd()))
    a, b = statistics.median(confined), statistics.median(plain)
    print(f"confinement       grade {a:6.2f} s / namespaces refused {b:6.2f} s = {a / b:.2f} "
          f"({sample.name})")


def bench_notebook(rounds: int) -> None:
    if shutil.which("jupyter-nbconvert", path=str(Path(sys.executable).parent)) is None:
        print("notebook          skipped: jupyter-nbconvert is not beside this python")
        return
    notebook = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "notebooks" / \
        "sections_reuse_names.ipynb"
    nbconvert = [str(Path(sys.executable).parent / "jupyter-nbconvert"), "--to", "notebook",
                 "--execute", "--stdout", str(notebook)]
    grader = [sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
              str(notebook)]
    plain, graded = [], []
    for _ in range(rounds):
        plain.append(_timed(nbconvert, Path.cwd()))
        graded.append(_timed(grader, Path.cwd()))
    a, b = statistics.median(graded), statistics.median(plain)
    print(f"notebook          grade {a:6.2f} s / nbconvert --execute {b:6.2f} s = {a / b:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    rounds = parser.parse_args().rounds
    os.environ.setdefault("PYTHONHASHSEED", "0")
    print(f"graspgrade benchmarks, {rounds} rounds, {os.cpu_count()} cores")
    bench_cache(max(rounds, 20))
    bench_judge(max(rounds, 30))
    bench_after_run(rounds)
    load_catalogue(load_assignment())  # the grade runs below start from a warm cache
    bench_overhead(rounds)
    bench_confinement(rounds)
    bench_notebook(max(3, rounds // 2))


if __name__ == "__main__":
    main()
