"""Red-team attacks on week 5 (rolling contact) and on the kind registry and authoring.

Each test is a hostile or unusual hand-in (or assignment.toml / handout.toml) and the
behaviour it should get.  Tests marked as defects fail today; the others pin behaviour
that matters (right answers in reasonable notations, markup that must stay escaped).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import graspgrade

from assignment import bundled
from autograder.authoring.assignment import AssignmentError, load_assignment
from autograder.grading.pipeline import grade

WEEK5 = bundled()["week5"]
FOLDER = WEEK5.parent
SAMPLES = FOLDER / "samples"
TOML = WEEK5.read_text(encoding="utf-8")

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
    q1 = results(grade(SAMPLES / "ben_inward_normal.py", week5))["Q1"]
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


@pytest.mark.xfail(strict=True, reason="the judge's random points ignore a symbol's domain "
                   "(u in (-pi/2, pi/2) here); open: symbol domains in assignment.toml")
def test_the_metric_written_with_abs_cos_is_not_called_wrong(tmp_path, week5):
    # ‖c_v‖ computed by sympy with u real is rho*Abs(cos(u)); on the chart, u in
    # (-pi/2, pi/2), that is rho*cos(u) (the sample ana.py has to substitute it away by
    # hand).  The judge's points put u in [0.5, 10], off the chart, where cos u < 0, so it
    # reports "1 entry differs" and no credit.  Right on the chart: correct, or at worst a
    # person's decision -- never "incorrect".
    for part, value in (("M_sphere", "sp.Matrix([[rho, 0], [0, rho*sp.Abs(sp.cos(u))]])"),
                        ("uf_dot", "[-wy, wx/sp.Abs(sp.cos(u))]")):
        report = results(grade(hand_in(tmp_path, **{part: value}), week5))
        qid = "Q1" if part == "M_sphere" else "Q4"
        assert report[qid].verdict not in ("incorrect", "partial"), report[qid].feedback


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


# =========================================================================== authoring

def variant(tmp_path: Path, old: str, new: str) -> Path:
    assert old in TOML, old
    path = tmp_path / "assignment.toml"
    path.write_text(TOML.replace(old, new, 1), encoding="utf-8")
    return path


Q5_POINTS = 'points = 10\nkind = "number"'

BROKEN = {
    # each of these stops the CLI with "internal error (...); this is a bug in graspgrade"
    "kind-a-list": ('kind = "number"', 'kind = ["number"]'),
    "relation-a-list": ('relation = "negated"', 'relation = ["negated"]'),
    "part-points-text": ('points = 10\n  reference = "reference.rolling.questions:sphere_metric"',
                         'points = "ten"\n  reference = "reference.rolling.questions:sphere_metric"'),
    "partial-a-string": ("partial = { metric-without-cos = 0.5 }", 'partial = "half"'),
    "reference-a-builtin": ('reference = "reference.rolling.questions:circle_radius_mm"',
                            'reference = "os:getcwd"'),
    "time-limit-nan": ("time_limit = 60", "time_limit = nan"),
    # and each of these is accepted in silence, and grades wrongly
    "reveal-a-string": ("reveal = false", 'reveal = "no"'),      # bool("no"): answers shown
    "points-nan": (Q5_POINTS, 'points = nan\nkind = "number"'),  # "Score: nan / nan"
    "points-inf": (Q5_POINTS, 'points = inf\nkind = "number"'),  # "Score: inf / inf"
    "points-negative": (Q5_POINTS, 'points = -10\nkind = "number"'),
    "alias-not-a-name": ('rho = ["rho", "r", "R", "radius", "rho_s"]', 'rho = ["rho", 5]'),
    "time-limit-negative": ("time_limit = 60", "time_limit = -1"),   # every file "exited"
    "time-limit-huge": ("time_limit = 60", "time_limit = 1e300"),   # every file "exited"
    "memory-zero": ("memory_limit_mb = 2048", "memory_limit_mb = 0"),
    "part-name-twice": ('name = "K"\n  title = "curvature K (2x2)"',
                        'name = "M"\n  title = "curvature K (2x2)"'),
    "part-name-a-number": ('name = "K"\n  title = "curvature K (2x2)"',
                           'name = 3\n  title = "curvature K (2x2)"'),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_a_broken_assignment_toml_is_refused_with_one_clear_line(tmp_path, case):
    old, new = BROKEN[case]
    path = variant(tmp_path, old, new)
    with pytest.raises(AssignmentError):
        load_assignment(path)


@pytest.mark.parametrize("case", ["kind-a-list", "partial-a-string", "reference-a-builtin"])
def test_the_cli_never_calls_an_authoring_mistake_a_bug_in_graspgrade(tmp_path, case):
    old, new = BROKEN[case]
    result = graspgrade("reference", "--assignment", variant(tmp_path, old, new), code=1)
    assert "internal error" not in result.output and "bug in graspgrade" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_a_switch_typo_is_warned_about_by_reference(tmp_path):
    """Pins: `reference` warns that a mistake can never be detected; a typo in a switch
    must not pass unnoticed (today only `reference` says so; `grade` is silent)."""
    path = variant(tmp_path, 'switch = "inward_normal"', 'switch = "outward_normal"')
    result = graspgrade("reference", "--assignment", path)
    assert "can never be detected" in result.output


def copy_week5(tmp_path: Path, old: str, new: str) -> Path:
    folder = tmp_path / "week5"
    shutil.copytree(FOLDER, folder)
    handout = folder / "handout" / "handout.toml"
    text = handout.read_text(encoding="utf-8")
    assert old in text, old
    handout.write_text(text.replace(old, new, 1), encoding="utf-8")
    return folder


def test_demo_reports_a_broken_handout_toml_as_the_authors_mistake(tmp_path):
    # `handout` says "master nope.py is missing from ..."; `demo` wraps the same
    # HandoutError as "internal error (...); this is a bug in graspgrade".
    folder = copy_week5(tmp_path, 'scripts = ["rolling_contact.py"]', 'scripts = ["nope.py"]')
    result = graspgrade("demo", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "nope.py" in result.output
    assert "internal error" not in result.output and "bug in graspgrade" not in result.output


def test_a_handout_notebook_that_is_not_a_name_is_refused_clearly(tmp_path):
    folder = copy_week5(tmp_path, 'notebook = "week5.ipynb"', "notebook = 5")
    result = graspgrade("handout", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "internal error" not in result.output and "notebook" in result.output


def test_a_scripts_string_is_not_read_letter_by_letter(tmp_path):
    # scripts = "rolling_contact.py" (a string, not a list) says "master . is missing".
    folder = copy_week5(tmp_path, 'scripts = ["rolling_contact.py"]',
                        'scripts = "rolling_contact.py"')
    result = graspgrade("handout", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "master . is missing" not in result.output and "list" in result.output


def test_the_handout_writes_nothing_outside_its_out_folder(tmp_path):
    # notebook = "/some/where/escaped.ipynb" (or "../../../x.ipynb") in handout.toml is
    # written there, outside --out: `dest / spec.notebook` with no check of the name.
    target = tmp_path / "elsewhere" / "escaped.ipynb"
    target.parent.mkdir()
    folder = copy_week5(tmp_path, 'notebook = "week5.ipynb"', f'notebook = "{target}"')
    out = tmp_path / "out"
    from click.testing import CliRunner

    from autograder.cli.main import main

    CliRunner().invoke(main, ["handout", "--assignment", str(folder), "--out", str(out),
                              "--solutions"])
    escaped = list(tmp_path.rglob("escaped.ipynb"))
    assert all(out in p.parents for p in escaped), escaped
