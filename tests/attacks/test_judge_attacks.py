"""Answers built to hang or fool the judge, in the grader's own process: each ends in a
verdict with its reason, never a hang and never undeserved points.  With week 5's answers:
forgeries that agree with the reference only at its points, answers sympy cannot print,
hostile numbers for the number and checked kinds, and the false verdicts a judge must not
give (right answers in reasonable notations, partial credit as declared)."""

import json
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
from autograder import budget
from autograder.budget import Deadline, OverBudget, wall_backstop
from autograder.grading.pipeline import grade
from autograder.judging.compare import _random_points, domains_of
from autograder.judging.judge import Judge
from autograder.judging.reference_truth import ReferenceTruth
from autograder.sandbox import ForkServer, capture, collect, start_runs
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
            futures = start_runs(submission, assignment.limits, pool, 1, {}, None)
            captured = capture(submission, futures)
    finally:
        submission.close()
    clear_cache()  # sympy remembers the expansions of the run above, which would be too quick
    table = reference_table(assignment, expected, budget_s=0.05)
    judged = judge(bind(captured, assignment, table), assignment, table)
    verdict = next(j for j in judged if j.question.id == "Q3").verdicts[0]
    assert verdict.status == "needs-review"
    assert "more than the 0.05 s of computing this question may take" in verdict.notes[0]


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
        assert 0 < signal.getitimer(signal.ITIMER_PROF)[0] <= outer.seconds
        assert 0 < signal.getitimer(signal.ITIMER_REAL)[0] <= wall_backstop(outer.seconds)


def test_an_inner_deadline_handles_its_own_expiry_and_hands_the_rest_back():
    spin_inside(Deadline(5.0), Deadline(0.05))  # returns: the inner one expired, and only it
    assert signal.getitimer(signal.ITIMER_PROF)[0] == signal.getitimer(signal.ITIMER_REAL)[0] == 0


def test_a_deadline_counts_cpu_time_not_waiting():
    """Time the process spends not computing (a machine busy with other work, here a sleep)
    is not charged: 0.3 s asleep inside a budget of 0.1 s of CPU is not over it."""
    with Deadline(0.1):
        time.sleep(0.3)


def test_a_deadline_has_a_wall_clock_backstop(monkeypatch):
    """Work that waits rather than computes is still stopped, at the wall-clock backstop."""
    monkeypatch.setattr(budget, "WALL_FACTOR", 1)
    monkeypatch.setattr(budget, "WALL_EXTRA_S", 0.1)
    deadline = Deadline(0.05)
    with pytest.raises(OverBudget) as raised:
        with deadline:
            time.sleep(5)
    assert deadline.expired(raised.value)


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

# A right week-5 hand-in, one answer per line, in the course script's symbols.
RIGHT = {
    "M": "sp.Matrix([[R, 0], [0, R*sp.cos(u)]])",
    "T": "sp.Matrix([[0, -sp.tan(u)/R]])",
    "Kmat": "sp.eye(2)/R",
    "omega": "sp.Matrix([0, sp.Rational(1, 10), sp.Rational(1, 10)])",
    "diameter": "2",
}
HEAD = "import sympy as sp\nR, u, v = sp.symbols('R u v')\n"


@pytest.fixture(scope="module")
def week5():
    return load_assignment(WEEK5)


@pytest.fixture(scope="module")
def judged(week5):
    """``grade`` of a week-5 hand-in, its run forked from a server of week 5's packages: these
    tests are of the judge, not of how a run starts (tests/sandbox/test_scripts.py shows a
    forked run ending as a fresh one)."""
    with ForkServer(week5.limits.packages) as server:
        yield lambda path: grade(path, week5, fork_server=server.live_address())


def hand_in(folder: Path, name: str = "hand_in", **answers: str) -> Path:
    """A week-5 script: the right answers, with ``answers`` in place of some."""
    lines = [HEAD] + [f"{k} = {answers.get(k, v)}" for k, v in RIGHT.items()]
    path = folder / f"{name}.py"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def results(report) -> dict:
    return {q.question.id: q for q in report.questions}


def part(report, qid: str, name: str):
    return next(p for p in results(report)[qid].parts if p.part.name == name)


# =========================================================================== forgery

def _junk(week5) -> str:
    """A product that vanishes at the judge's fixed points for u (seed 0, {R, u}, in the
    declared domain): whoever reads the grader's source knows them."""
    R, u = sp.symbols("R u")
    points = _random_points({R, u}, 0, domains_of(week5.symbols))
    return "*".join(f"(u - sp.Rational({p[u].p}, {p[u].q}))" for p in points)


def test_a_wrong_answer_with_a_float_that_agrees_only_at_the_fixed_points_is_refused(
        tmp_path, week5, judged):
    # -tan(u)/R + (u - u1)(u - u2)(u - u3): wrong everywhere but at the judge's points.  The
    # exact reading of the same value is left undecided by the proof; a float reading is
    # never proved, and is also compared at points drawn afresh, which the forgery misses.
    T = f"sp.Matrix([[0, -sp.tan(u)/R + 1.0*{_junk(week5)}]])"
    t = part(judged(hand_in(tmp_path, T=T)), "Q1", "T")
    assert t.verdict.status != "correct", t.verdict


def test_the_same_forgery_without_a_float_is_not_accepted(tmp_path, week5, judged):
    """Pins the exact path: with exact numbers the proof refuses to call it equal."""
    T = f"sp.Matrix([[0, -sp.tan(u)/R + {_junk(week5)}]])"
    t = part(judged(hand_in(tmp_path, T=T)), "Q1", "T")
    assert t.verdict.status != "correct", t.verdict


def test_the_forgery_does_vanish_at_the_fixed_points(week5):
    """What the two tests above rely on: at the judge's own points the junk is zero."""
    R, u = sp.symbols("R u")
    junk = sp.sympify(_junk(week5).replace("sp.", ""))
    for point in _random_points({R, u}, 0, domains_of(week5.symbols)):
        assert junk.xreplace(point) == 0


# =========================================================================== hangs

def test_a_report_of_an_answer_that_sympy_cannot_print_is_written_in_bounded_time(tmp_path):
    # The judge gives up on it after its 10 s (needs-review), but writing the report prints
    # the value: sympy's printers (sstr, latex, pretty) order an Add's numeric terms by
    # evaluating them, and evaluating sin(exp(exp(100))) needs ~1e43 bits of e.
    path = hand_in(tmp_path, T="sp.Matrix([[0, -sp.tan(u)/R + sp.sin(sp.exp(sp.exp(100)))]])")
    env = dict(os.environ, TMPDIR=str(tmp_path))
    env.pop("GRASPGRADE_DEBUG", None)
    command = [sys.executable, "-m", "autograder.cli", "grade", "--assignment", "week5",
               "--format", "json", "--out", str(tmp_path / "r.json"), str(path)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=90)
    except subprocess.TimeoutExpired:
        pytest.fail("grade --format json did not finish within 90 s")
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "r.json").read_text(encoding="utf-8"))
    assert next(q for q in report["questions"] if q["id"] == "Q1")["verdict"] != "correct"


# =========================================================================== false verdicts

def test_a_catalogued_mistake_is_not_also_named_as_a_relation(tmp_path, judged):
    # The inward normal's K is exactly -K: the switch explains it, and "sign-flipped" (whose
    # partial credit Q1 does not declare for K) would only say it again.
    k = part(judged(hand_in(tmp_path, Kmat="-sp.eye(2)/R")), "Q1", "K")
    assert k.verdict.mistakes == ("inward-normal",)


def test_an_exact_irrational_omega_is_judged_by_the_checker(tmp_path, judged):
    for omega in ("[0, sp.sqrt(2), 1]", "[0, sp.pi, 1]"):
        got = part(judged(hand_in(tmp_path, omega=omega, diameter="0")), "Q2.2", "omega")
        assert got.verdict.status == "correct", (omega, got.verdict)


def test_the_metric_written_with_abs_cos_is_not_called_wrong(tmp_path, judged):
    # ‖c_v‖ computed by sympy with u real is R*Abs(cos(u)); on the chart, u in (-pi/2, pi/2)
    # as week 5's [symbols] says, that is R*cos(u).
    report = judged(hand_in(tmp_path, M="sp.Matrix([[R, 0], [0, R*sp.Abs(sp.cos(u))]])"))
    assert part(report, "Q1", "M").verdict.status == "correct"


def test_a_complex_number_is_no_diameter(tmp_path, judged):
    for value in ("2 + sp.acos(2)/100", "2 + (-1)**sp.Rational(1, 3)/10", "2 + sp.I/1000"):
        got = part(judged(hand_in(tmp_path, diameter=value)), "Q2.2", "diameter")
        assert got.verdict.status != "correct", (value, got.verdict)


# =========================================================================== notations that
# must stay accepted

def test_right_answers_in_reasonable_notations_are_accepted(tmp_path, judged):
    report = judged(hand_in(
        tmp_path,
        T="[0, -sp.tan(u)/R]",                             # a flat list for the 1x2 row
        Kmat="1/R*sp.eye(2)",
        M="sp.diag(R, R*sp.cos(u))",
        omega="(0, 0.1, 0.1)",                             # a tuple of Python numbers
        diameter="'2'",                                    # text
    ))
    assert report.score == 65, {q: r.feedback for q, r in results(report).items()}
    for omega in ("[0.0, 1.0, 2.0]", "[[0], [sp.Rational(1, 10)], [0.1]]"):
        report = judged(hand_in(tmp_path, omega=omega, diameter="2*sp.Rational(1, 10)/0.1"))
        assert part(report, "Q2.2", "omega").verdict.status == "correct", omega


def test_hostile_numbers_for_q2_2_end_in_a_verdict_not_a_crash(tmp_path, judged):
    cases = {"diameter": ["1e308*10", "sp.Float('1e308')*10", "sp.nan", "sp.zoo",
                          "R/u", "True", "[2, 3]"],
             "omega": ["[1e308*10, 0, 1]", "[sp.nan, 0, 1]", "[R, 0, u]",
                       "sp.eye(3)", "[True, False, True]", "'<b>x</b>'",
                       "[sp.Float('1e-310'), 0, 1]", "[0]*10000"]}
    for name, values in cases.items():
        for value in values:
            got = part(judged(hand_in(tmp_path, **{name: value})), "Q2.2", name)
            assert got.verdict.status in ("incorrect", "missing", "needs-review"), (
                value, got.verdict)
