"""Fork-server benchmark: a scripts' server that imports the assignment's packages before its
first run, against one that imports only sympy, grading the same hand-ins side by side.

    python benchmarks/bench_preload.py [--rounds R] [--assignment week4]

Each round starts both servers (in turn, which first alternating) and grades every bundled
sample of the assignment once through each, forked as a batch forks them.  It prints, per
round and as medians, the CPU time of the server (its start and the forked runs) and of the
grading beside it (what a batch of a class spends), and the ratio preloaded / sympy only (below 1 is a
saving).  Verdicts are compared too: a difference is printed and the exit status is 1.
Linux only (the portable path forks nothing).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
from pathlib import Path

from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from autograder.sandbox import ForkServer

ROOT = Path(__file__).resolve().parent.parent


def graded_through(server_of, assignment, samples: list[Path]) -> tuple[float, list]:
    """CPU seconds of a server (``server_of()``: its start and the runs forked from it, all
    counted once it has ended and been waited for) and of this process's grading, and each
    sample's verdicts."""
    verdicts = []
    before = cpu()
    with server_of() as server:
        address = server.live_address()
        for sample in samples:
            report = grade(sample, assignment, jobs=1, fork_server=address)
            verdicts.append([(q.question.id, q.verdict, q.score) for q in report.questions])
    return cpu() - before, verdicts


def cpu() -> float:
    """User + system time of this process and of its children that have been waited for."""
    own, children = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                     resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--assignment", default="week4")
    args = parser.parse_args()
    assignment = load_assignment(ROOT / "assignment" / args.assignment / "assignment.toml")
    samples = sorted(p for p in (ROOT / "assignment" / args.assignment / "samples").iterdir()
                     if p.suffix != ".ipynb")  # (a notebook's kernel preloads nothing more)
    packages = assignment.limits.packages

    def preloaded():
        return ForkServer(packages)

    def sympy_only():
        return ForkServer(packages, preload=())

    grade(samples[0], assignment)  # the reference cache built, once, before any round
    times = {"preloaded": [], "sympy only": []}
    differ = False
    for n in range(args.rounds):
        order = [("preloaded", preloaded), ("sympy only", sympy_only)][::1 if n % 2 else -1]
        seen = {}
        for name, server_of in order:
            spent, seen[name] = graded_through(server_of, assignment, samples)
            times[name].append(spent)
        differ |= seen["preloaded"] != seen["sympy only"]
        print(f"round {n + 1}: preloaded {times['preloaded'][-1]:.2f} CPU-s, sympy only "
              f"{times['sympy only'][-1]:.2f} CPU-s, ratio "
              f"{times['preloaded'][-1] / times['sympy only'][-1]:.2f}")
    medians = {k: statistics.median(v) for k, v in times.items()}
    print(f"{args.assignment}, {len(samples)} hand-ins of scripts: median preloaded "
          f"{medians['preloaded']:.2f} CPU-s, sympy only {medians['sympy only']:.2f} CPU-s, "
          f"ratio {medians['preloaded'] / medians['sympy only']:.2f}")
    if differ:
        print("the verdicts differ between the two servers")
        sys.exit(1)


if __name__ == "__main__":
    main()
