"""Answers built to hang or fool the judge, in the grader's own process: each ends in a
verdict with its reason, never a hang and never undeserved points."""

import signal
import time
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache

import pytest
import sympy as sp
from conftest import ADVERSARIAL, reference_table
from sympy.core.cache import clear_cache

from autograder.authoring.assignment import load_assignment
from autograder.budget import Deadline, OverBudget
from autograder.grading.pipeline import grade
from autograder.judging.judge import Judge
from autograder.judging.reference_truth import ReferenceTruth
from autograder.sandbox import capture, collect, start_runs


@lru_cache(maxsize=None)
def questions(name: str) -> dict:
    report = grade(ADVERSARIAL / name, load_assignment()).to_json()
    return {q["id"]: q for q in report["questions"]}


def test_a_huge_exponent_is_refused_before_any_arithmetic(assignment, expected):
    q1 = questions("judge_huge_exponent.py")["Q1"]  # the decoder refuses it first...
    assert q1["verdict"] == "missing" and "an exponent larger than 1000" in q1["feedback"]
    # ...and a value that reached the judge some other way is refused there too
    x = sp.Symbol("x")
    value = sp.ImmutableMatrix(6, 6, lambda i, j: x ** (10**1999) if i == j == 0 else 0)
    question = assignment.question("Q1")
    verdict = Judge(assignment, ReferenceTruth(assignment, expected)).accept(
        value, question, question.parts[0])
    assert verdict.status == "needs-review"
    assert "raises to a power larger than 1000" in verdict.notes[0]


def test_an_answer_too_large_to_judge_goes_to_a_person(assignment, expected):
    assert "could not be read" in questions("judge_many_nodes.py")["Q1"]["feedback"]
    big = sp.Add(*sp.symbols("x0:3000"))
    value = sp.ImmutableMatrix(6, 6, lambda i, j: big + i + j)
    question = assignment.question("Q1")
    verdict = Judge(assignment, ReferenceTruth(assignment, expected)).accept(
        value, question, question.parts[0])
    assert verdict.status == "needs-review" and "more than 20,000 terms" in verdict.notes[0]


def test_zeros_in_disguise_are_proved_or_sent_to_a_person_within_the_budget(assignment,
                                                                             expected):
    assert questions("judge_zero_in_disguise.py")["Q3"]["verdict"] in ("correct",
                                                                      "needs-review")
    # the same answer with a budget too small to prove it: a person decides, with the reason
    from autograder.grading.bind import bind
    from autograder.grading.verdicts import judge

    submission = collect(ADVERSARIAL / "judge_zero_in_disguise.py")
    try:
        with ThreadPoolExecutor(1) as pool:
            futures = start_runs(submission, assignment.limits, pool, 1, set(), None)
            captured = capture(submission, futures)
    finally:
        submission.close()
    clear_cache()  # sympy remembers the expansions of the run above, which would be too quick
    table = reference_table(assignment, expected, budget_s=0.05)
    judged = judge(bind(captured, assignment, table), assignment, table)
    verdict = next(j for j in judged if j.question.id == "Q3").verdicts[0]
    assert verdict.status == "needs-review"
    assert "longer than the 0.05 s this question may take" in verdict.notes[0]


def test_many_unnamed_variants_of_the_answer_earn_nothing_and_go_to_a_person():
    q = questions("shotgun_guesses.py")
    assert q["Q1"]["verdict"] == "needs-review" and q["Q1"]["score"] == 0
    assert "found only by its value, among" in q["Q1"]["feedback"]
    assert all(q[i]["score"] == 0 for i in q)


def test_the_unknown_is_never_its_own_answer():
    q = questions("unknown_as_its_own_answer.py")
    assert q["Q4"]["verdict"] == "correct"  # r is the fingertip radius here...
    assert q["Q4r"]["verdict"] == "incorrect"  # ...so r_crit = r cannot be read as w
    assert "r_crit is r itself, the unknown to solve for" in q["Q4r"]["feedback"]


def spin_inside(outer: Deadline, inner: Deadline) -> None:
    """Loop forever inside ``inner`` inside ``outer``; ``inner`` handles only its own expiry."""
    with outer:
        try:
            with inner:
                while True:
                    pass
        except OverBudget as error:
            if not inner.expired(error):
                raise
        assert 0 < signal.getitimer(signal.ITIMER_REAL)[0] <= outer.seconds


def test_an_inner_deadline_handles_its_own_expiry_and_hands_the_rest_back():
    spin_inside(Deadline(5.0), Deadline(0.05))  # returns: the inner one expired, and only it
    assert signal.getitimer(signal.ITIMER_REAL)[0] == 0


def test_an_outer_deadline_is_not_swallowed_by_an_inner_one():
    outer = Deadline(0.05)
    with pytest.raises(OverBudget) as raised:
        spin_inside(outer, Deadline(5.0))
    assert outer.expired(raised.value)
    started = time.monotonic()
    time.sleep(0.1)  # nothing is left armed afterwards
    assert time.monotonic() - started >= 0.1
