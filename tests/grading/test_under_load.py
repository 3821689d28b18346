"""Grading beside CPU hogs decides as grading on a quiet machine.

Budgets count CPU time (the judge's per question, a script's alarm, a notebook cell's), so a
busy machine makes grading slower, never different.  The hand-ins chosen spend their budgets
in several ways: a notebook cell that never ends, the week 5 checker rolling a sphere,
week 4's hulls, a notebook and a week 3 folder, side by side as the corpus is graded.  The
hogs are one per core: every core is kept busy (with the other test workers besides), so
each grading gets at most a share of one; more hogs only burn more of the suite's CPU in the
same way.  The whole corpus, quiet and
loaded side by side with the times, is ``benchmarks/under_load.py``.
"""

from __future__ import annotations

import pytest
from conftest import HAND_INS, graded_both_ways, summary

from autograder.grading.pipeline import default_jobs
from benchmarks.under_load import cpu_hogs

CHOSEN = ("week3/magics_input_loop.ipynb", "week5/ana",
          "week5/chloe.ipynb", "week4/eve_pdf", "week3/alice")


@pytest.fixture(scope="module")
def loaded() -> dict:
    items = {f"{week}/{path.name}": (path, week) for path, week in HAND_INS}
    chosen = [items[name] for name in CHOSEN if name in items]
    assert len(chosen) == len(CHOSEN), sorted(set(CHOSEN) - set(items))
    with cpu_hogs(default_jobs()):  # (as the corpus is graded: side by side, forked runs)
        return dict(zip(CHOSEN, graded_both_ways(chosen)))


@pytest.mark.parametrize("name", CHOSEN)
def test_a_busy_machine_changes_no_verdict(name, corpus, loaded):
    quiet_full, quiet_kit = corpus[name][2:]
    loaded_full, loaded_kit = loaded[name]
    assert summary(loaded_full) == summary(quiet_full)
    assert summary(loaded_kit) == summary(quiet_kit)
