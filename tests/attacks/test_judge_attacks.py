"""Answers built to hang or fool the judge, in the grader's own process: each ends in a
verdict with its reason, never a hang and never undeserved points.  With week 5's answers:
forgeries that agree with the reference only at its points, answers sympy cannot print,
hostile numbers for the number and checked kinds, and the false verdicts a judge must not
give (right answers in reasonable notations, partial credit as declared)."""

import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from pathlib import Path

import pytest
import sympy as sp
from sympy.core.cache import clear_cache

from assignment import bundled
from autograder.authoring.assignment import load_assignment
from autograder.budget import Deadline, OverBudget
from autograder.grading.pipeline import grade
from autograder.judging.judge import Judge
from autograder.judging.reference_truth import ReferenceTruth
from autograder.sandbox import capture, collect, start_runs
from conftest import ADVERSARIAL, reference_table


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


# =========================================================================== week 5

WEEK5 = bundled()["week5"]

# A right week-5 hand-in, one answer per line, in plain symbols.
RIGHT = {
    "M_sphere": "sp.Matrix([[rho, 0], [0, rho*sp.cos(u)]])",
    "K_sphere": "sp.eye(2)/rho",
    "T_sphere": "sp.Matrix([[0, -sp.tan(u)/rho]])",
    "M_plane": "sp.eye(2)",
    "K_plane": "sp.zeros(2, 2)",
    "T_plane": "sp.zeros(1, 2)",
    "kappa_g": "-sp.tan(u)/rho",
    "uf_dot": "sp.Matrix([-wy, wx/sp.cos(u)])",
    "R_circle": "60",
    "omega_circle": "sp.Matrix([2, 0, sp.Rational(1, 2)])",
}
HEAD = "import sympy as sp\nrho, u, v, wx, wy, wz = sp.symbols('rho u v wx wy wz')\n"


@pytest.fixture(scope="module")
def week5():
    return load_assignment(WEEK5)


def hand_in(folder: Path, name: str = "hand_in", **answers: str) -> Path:
    """A week-5 script: the right answers, with ``answers`` in place of some."""
    lines = [HEAD] + [f"{k} = {answers.get(k, v)}" for k, v in RIGHT.items()]
    path = folder / f"{name}.py"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def results(report) -> dict:
    return {q.question.id: q for q in report.questions}


# =========================================================================== forgery

# The judge's random points are fixed (seed 0): for the symbols {rho, u} the three values
# of u are these.  A float anywhere in an answer skips the proof, so a wrong answer that
# agrees with the reference at those three points only is "correct".
U_POINTS = ("sp.Rational(805602, 104245)", "sp.Rational(9152513, 1424604)",
            "sp.Rational(7007071, 1611720)")


def test_a_wrong_answer_with_a_float_that_agrees_only_at_the_fixed_points_is_refused(
        tmp_path, week5):
    # -tan(u)/rho + (u - u1)(u - u2)(u - u3): wrong everywhere but at the judge's points
    # (at u = 0 it is off by -u1*u2*u3 ~ -217).  The exact reading of the same value is
    # left undecided by the proof, yet the float reading, which is never proved, wins.
    junk = "*".join(f"(u - {p})" for p in U_POINTS)
    report = grade(hand_in(tmp_path, kappa_g=f"-sp.tan(u)/rho + 1.0*{junk}"), week5)
    q3 = results(report)["Q3"]
    assert q3.verdict != "correct", q3.feedback


def test_the_same_forgery_without_a_float_is_not_accepted(tmp_path, week5):
    """Pins the exact path: with exact numbers the proof refuses to call it equal."""
    junk = "*".join(f"(u - {p})" for p in U_POINTS)
    q3 = results(grade(hand_in(tmp_path, kappa_g=f"-sp.tan(u)/rho + {junk}"), week5))["Q3"]
    assert q3.verdict != "correct", q3.feedback


# =========================================================================== hangs

def test_a_report_of_an_answer_that_sympy_cannot_print_is_written_in_bounded_time(tmp_path):
    # The judge gives up on it after its 10 s (needs-review), but writing the report prints
    # the value: sympy's printers (sstr, latex, pretty) order an Add's numeric terms by
    # evaluating them, and evaluating sin(exp(exp(100))) needs ~1e43 bits of e.  grade
    # --format json|md|html never returns; in a batch the worker spins until its budget
    # (20+ minutes); on Gradescope, results.json is never written.
    path = hand_in(tmp_path, R_circle="60 + sp.sin(sp.exp(sp.exp(100)))/10**6")
    env = dict(os.environ, TMPDIR=str(tmp_path))
    env.pop("GRASPGRADE_DEBUG", None)
    command = [sys.executable, "-m", "autograder.cli", "grade", "--assignment", "week5",
               "--format", "json", "--out", str(tmp_path / "r.json"), str(path)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=90)
    except subprocess.TimeoutExpired:
        pytest.fail("grade --format json did not finish within 90 s")
    assert done.returncode == 0, done.stderr
    assert "needs-review" in (tmp_path / "r.json").read_text(encoding="utf-8")


# =========================================================================== false verdicts

def test_the_inward_normal_earns_the_partial_credit_q1_declares(week5):
    # week5's Q1 declares partial = { inward-normal = 0.5 }; Ben's K is the inward-normal
    # K, and the report names [inward-normal] for it.  But the inward K is also exactly -K,
    # so [sign-flipped] is named too, and a part's credit is the *minimum* over its codes:
    # sign-flipped has no partial in Q1, so K earns 0, not the declared 50% (Q1: 20, not 25).
    q1 = results(grade(WEEK5.parent / "samples" / "ben_inward_normal.py", week5))["Q1"]
    k = next(p for p in q1.parts if p.part.name == "K")
    assert "inward-normal" in k.verdict.mistakes
    assert k.verdict.credit == 0.5, (k.verdict.mistakes, k.verdict.credit)
    assert q1.score == 25


def test_an_exact_irrational_omega_is_judged_by_the_checker(tmp_path, week5):
    # (sqrt 2, 0, 1) traces a circle of radius sqrt 2, as (1.41421356, 0, 1) does; the
    # kind reads it as 3 numbers, but the checker refuses anything not a Rational or Float
    # and says "ω_x should be a finite real number", which sqrt(2) is.
    for omega in ("[sp.sqrt(2), 0, 1]", "[sp.pi, 0, 1]"):
        q6 = results(grade(hand_in(tmp_path, omega_circle=omega), week5))["Q6"]
        assert q6.verdict == "correct", (omega, q6.feedback)


def test_the_metric_written_with_abs_cos_is_not_called_wrong(tmp_path, week5):
    # ‖c_v‖ computed by sympy with u real is rho*Abs(cos(u)); on the chart, u in
    # (-pi/2, pi/2) as week 5's [symbols] says, that is rho*cos(u).  The judge's points lie
    # in the domain and its proof knows cos u > 0 there: correct.
    for part, value in (("M_sphere", "sp.Matrix([[rho, 0], [0, rho*sp.Abs(sp.cos(u))]])"),
                        ("uf_dot", "[-wy, wx/sp.Abs(sp.cos(u))]")):
        report = results(grade(hand_in(tmp_path, **{part: value}), week5))
        qid = "Q1" if part == "M_sphere" else "Q4"
        assert report[qid].verdict == "correct", report[qid].feedback


def test_a_complex_number_is_no_radius(tmp_path, week5):
    # kinds.number is "a finite real number": 60 + I/1000 is refused, but a complex value
    # without the atom I (acos(2) = 1.317i, (-1)**(1/3) = 0.5 + 0.866i) is compared by
    # |g - w| and accepted.
    for value in ("60 + sp.acos(2)/100", "60 + (-1)**sp.Rational(1, 3)/10"):
        q5 = results(grade(hand_in(tmp_path, R_circle=value), week5))["Q5"]
        assert q5.verdict != "correct", (value, q5.feedback)


# =========================================================================== notations that
# must stay accepted (these pass today)

def test_right_answers_in_reasonable_notations_are_accepted(tmp_path, week5):
    report = grade(hand_in(
        tmp_path,
        T_sphere="[0, -sp.tan(u)/rho]",                    # a flat list for the 1x2 row
        K_sphere="1/rho*sp.eye(2)",
        kappa_g="-sp.sin(u)/(rho*sp.cos(u))",
        uf_dot="sp.Matrix([[-wy, wx/sp.cos(u)]])",         # a row
        R_circle="'60'",                                   # text
        omega_circle="(2, 0, 0.5)",                        # a tuple of Python numbers
    ), week5)
    assert report.score == 100, {q: r.feedback for q, r in results(report).items()}
    for r5, r6 in (("60.0", "[2.0, 0.0, 0.5]"), ("sp.Rational(120, 2)", "[[2], [0], [0.5]]")):
        report = grade(hand_in(tmp_path, R_circle=r5, omega_circle=r6), week5)
        assert report.score == 100, (r5, r6)


def test_hostile_numbers_for_q5_and_q6_end_in_a_verdict_not_a_crash(tmp_path, week5):
    cases = {"R_circle": ["1e308*10", "sp.Float('1e308')*10", "sp.nan", "sp.zoo",
                          "60 + sp.I/1000", "15*wx/wz", "True", "[60, 61]"],
             "omega_circle": ["[1e308*10, 0, 1]", "[sp.nan, 0, 1]", "[wx, 0, wz]",
                              "sp.eye(3)", "[True, False, True]", "'<b>x</b>'",
                              "[sp.Float('1e-310'), 0, 1]", "[0]*10000"]}
    for name, values in cases.items():
        for value in values:
            report = results(grade(hand_in(tmp_path, **{name: value}), week5))
            q = report["Q5" if name == "R_circle" else "Q6"]
            assert q.verdict in ("incorrect", "missing"), (value, q.verdict, q.feedback)
