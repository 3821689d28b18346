"""Week 5's reference (Montana 1988): the published forms and the derivation's steps, the
mistake switches, the rigid-body roll against Montana's contact equations, and the Q2.2
checkers against every kind of answer."""

import math
import re

import pytest
import sympy as sp

from reference.rolling import questions as q
from reference.rolling import rigid
from reference.rolling.kinematics import numeric_contact, rk4
from reference.rolling.paths import fit_circle
from reference.rolling.surfaces import frame, geometry, plane, sphere

R, u, v = sp.symbols("R u v")

# Montana's eq 15 for the sphere, as printed.
EQ15_M = sp.Matrix([[R, 0], [0, R * sp.cos(u)]])
EQ15_K = sp.Matrix([[1 / R, 0], [0, 1 / R]])
EQ15_T = sp.Matrix([[0, -sp.tan(u) / R]])
Q1 = {"M": q.sphere_metric, "K": q.sphere_curvature, "T": q.sphere_torsion}


def _same(a: sp.Basic, b: sp.Basic) -> bool:
    if isinstance(a, sp.MatrixBase):
        return a.shape == b.shape and sp.simplify(a - b) == sp.zeros(*a.shape)
    return sp.simplify(a - b) == 0


# Q1 ------------------------------------------------------------------------------------------

def test_the_sphere_is_montanas_eq15_in_its_printed_form():
    assert q.sphere_metric().answer == EQ15_M
    assert q.sphere_curvature().answer == EQ15_K
    assert q.sphere_torsion().answer == EQ15_T


def test_answers_and_steps_are_in_plain_symbols_as_the_course_script_writes_them():
    for compute in Q1.values():
        found = compute()
        values = [found.answer, *(x for xs in found.steps().values() for x in xs)]
        for value in values:
            assert all(s.assumptions0 == {"commutative": True} for s in value.free_symbols)
            assert {s.name for s in value.free_symbols} <= {"R", "u", "v"}


def test_the_steps_compose_as_the_course_script_composes_them():
    t, k = q.sphere_torsion().steps(), q.sphere_curvature().steps()
    normpu, normpvpos = t["normpu"][0], t["normpvpos"][0]
    xu, yu = t["xu"][0], t["yu"][0]
    assert (normpu, normpvpos) == (R, R * sp.cos(u))
    assert _same(t["Tb"][0], sp.Matrix.hstack(t["xuu"][0] / normpu, t["xuv"][0] / normpvpos))
    assert _same(yu.T * t["Tb"][0], EQ15_T)
    zu = k["zu"][0]
    assert _same(zu, xu.cross(yu))
    turn = sp.Matrix.hstack(zu.diff(u) / normpu, zu.diff(v) / normpvpos)
    assert _same(sp.Matrix.hstack(xu, yu).T * turn, EQ15_K)
    assert set(q.sphere_metric().steps()) == {"normpu", "normpvpos"}
    assert "zu" not in t and "Tb" not in k  # each answer carries the steps it is made of


def test_the_sphere_frame_is_orthonormal_right_handed_and_outward():
    chart = sphere()
    x, y, n = frame(chart)
    for a, b, want in ((x, x, 1), (y, y, 1), (n, n, 1), (x, y, 0), (x, n, 0), (y, n, 0)):
        assert sp.simplify(a.dot(b) - want) == 0
    assert sp.simplify(x.cross(y) - n) == sp.zeros(3, 1)
    assert sp.simplify(n.dot(chart.position) - chart.position.norm()) == 0  # outward


CHANGES = {
    "inward_normal": {"K": -EQ15_K},
    "unnormalised_tangents": {"K": sp.Matrix([[R**2 * sp.cos(u), 0], [0, R**2 * sp.cos(u)**2]]),
                              "T": sp.Matrix([[0, -R * sp.sin(u)]])},
    "metric_without_cos": {"M": sp.Matrix([[R, 0], [0, R]])},
}


@pytest.mark.parametrize("switch", sorted(CHANGES))
def test_each_switch_changes_what_it_should_and_nothing_else(switch):
    for name, compute in Q1.items():
        wrong = compute(**{switch: True}).answer
        assert _same(wrong, CHANGES[switch].get(name, compute().answer)), (name, wrong)


def test_the_inward_normal_shows_in_the_step_it_changes():
    steps = q.sphere_curvature(inward_normal=True).steps()
    assert _same(steps["zu"][0], -q.sphere_curvature().steps()["zu"][0])
    assert _same(steps["xu"][0], q.sphere_curvature().steps()["xu"][0])


def test_switches_are_keyword_only_and_default_off():
    with pytest.raises(TypeError):
        q.sphere_metric(True)
    assert q.sphere_curvature(inward_normal=False).answer == EQ15_K


# Q2.2: the rigid body, and Montana's equations as a second integration -----------------------

_CONTACT = numeric_contact(geometry(sphere(sp.Integer(1))),
                           geometry(plane(sp.symbols("u_o v_o", real=True))))


def montana_path(omega, duration, steps):
    """The contact on the plane by Montana's equations, in the chart continued past the
    poles (u beyond ±π/2): nothing here stops where the chart's formulas would."""
    path = rk4(lambda s: _CONTACT.rates(s, omega), (0.0,) * 5, duration / steps, steps)
    return [(s[2], s[3]) for s in path]


@pytest.mark.parametrize("omega, duration", [
    ((2.0, 0.0, 0.5), 4 * math.pi),    # on the equator, one full circle
    ((1.0, 0.4, 0.3), 2.0),            # rolling off the equator, towards the pole
    ((-1.0, 0.2, 3.0), 3.0),
    ((0.0, 1.0, 1.0), 2 * math.pi),    # along a meridian, through both poles
])
def test_the_rigid_body_rolls_as_montanas_equations_say(omega, duration):
    steps = 2000
    body, montana = rigid.roll(omega, duration, steps), montana_path(omega, duration, steps)
    assert max(math.dist(a, b) for a, b in zip(body, montana)) < 1e-6


ACCEPTED = [
    (sp.Matrix([0, sp.Rational(1, 10), sp.Rational(1, 10)]), 1.0),   # the course's example
    (sp.Matrix([0, 1, 2]), 0.5),
    (sp.Matrix([0.0, 0.1, 0.1]), 1.0),                                # as the script has it
    (sp.Matrix([2, 0, sp.Rational(1, 2)]), 4.0),                      # on the equator
    (sp.Matrix([-1, 0, 3]), 1 / 3),
    (sp.Matrix([0, -1, 3]), 1 / 3),
    (sp.Matrix([0, 1, 10]), 0.1),                  # closes before the pole
    (sp.Matrix([sp.Float("1e300"), 0, sp.Float("2.5e299")]), 4.0),
    (sp.Matrix([sp.Rational(1, 10**40), 0, sp.Rational(1, 10**40)]), 1.0),
    (sp.Matrix([0, 1, sp.Rational(1, 100)]), 100.0),   # too slow to close: judged on its arc
]


@pytest.mark.parametrize("omega, radius", ACCEPTED)
def test_the_checker_accepts_every_omega_whose_contact_traces_a_circle(omega, radius):
    assert q.traces_circle(omega) == (True, "the contact point traces a circle")
    assert q.path_of(omega).radius == pytest.approx(radius, rel=1e-5)


@pytest.mark.parametrize("omega, radius", ACCEPTED)
def test_every_accepted_omega_draws_that_circle_by_montanas_equations_too(omega, radius):
    w = [float(x) / float(max(abs(y) for y in omega)) for x in omega]
    window = 2 * math.pi / abs(w[2])
    duration = min(window, 120.0)
    points = montana_path(w, duration, max(1000, math.ceil(duration / 0.02)))
    fit = fit_circle(points)
    assert fit.spread < 1e-6
    assert fit.radius == pytest.approx(radius, rel=1e-5)
    assert fit.radius == pytest.approx(q.path_of(omega).radius, rel=1e-6)


def test_the_course_example_is_accepted_and_its_diameter_is_two():
    example = q.circle_example()
    assert example.shape == (3, 1) and all(e.is_Rational for e in example)
    assert float(q.circle_diameter()) == pytest.approx(2.0, rel=1e-6)


STRAIGHT = "the contact point travels in a straight line"
SPINS = "the contact point does not move on the plane: the sphere only spins"
STILL = "the sphere does not move at all, so neither does the contact point"
FAR_APART = ("the angular velocities differ by more than 300 orders of magnitude, "
             "more than the check can follow")


@pytest.mark.parametrize("omega, reason", [
    (sp.Matrix([1, 0, 0]), STRAIGHT),          # ωx alone: a line along −y (Q2.1)
    (sp.Matrix([0.1, 0, 0]), STRAIGHT),
    (sp.Matrix([0, 1, 0]), STRAIGHT),          # over the poles, straight on
    (sp.Matrix([0, 0, 1]), SPINS),
    (sp.Matrix([0, 0, 0]), STILL),
    (sp.Matrix([0.0, -0.0, 0.0]), STILL),
    (sp.Matrix([sp.Float("1e300"), 0, 0]), STRAIGHT),
    (sp.Matrix([0, 0, sp.Float("1e300")]), SPINS),
    (sp.Matrix([sp.Float("1e300"), 0, 1]), FAR_APART),
    (sp.Matrix([1, 0, sp.Float("1e-320")]), FAR_APART),
])
def test_the_checker_refuses_with_a_reason(omega, reason):
    assert q.traces_circle(omega) == (False, reason)


@pytest.mark.parametrize("omega", [
    sp.Matrix([1, 1, 1]),                                   # winds in towards the pole
    sp.Matrix([1, sp.Rational(1, 2), 0]),
    sp.Matrix([2, sp.Rational(1, 10**4), sp.Rational(1, 2)]),   # drifts off the equator
    sp.Matrix([sp.Rational(1, 1000), 1, 10]),               # a meridian, but not quite
])
def test_the_checker_refuses_paths_that_are_not_circles(omega):
    accepted, reason = q.traces_circle(omega)
    assert not accepted
    assert reason.startswith("the path is not a circle: its distance from the best-fitting "
                             "centre varies by ")
    assert re.fullmatch(r"\d+(\.\d+)?%", reason.rsplit(" ", 1)[1]), reason  # 190%, not 1.9e+02%


@pytest.mark.parametrize("entry", [sp.nan, sp.oo, -sp.oo, sp.zoo, sp.Float("nan"),
                                   sp.Float("inf"), sp.I, sp.Symbol("a"), sp.pi * sp.I,
                                   sp.Symbol("w") + 1])
def test_the_checker_refuses_what_is_not_a_finite_number(entry):
    assert q.traces_circle(sp.Matrix([entry, 0, 1])) == (
        False, "ω_x should be a finite real number")


@pytest.mark.parametrize("omega", [sp.Matrix([1, 2]), sp.Matrix([[1, 2, 3], [4, 5, 6]]),
                                   sp.zeros(0, 0), None, "2, 0, 0.5", 3, [1, 2], {"wx": 1},
                                   [float("nan"), 0, 1], [True, False, True]])
def test_the_checker_refuses_malformed_answers_without_raising(omega):
    accepted, reason = q.traces_circle(omega)
    assert accepted is False and reason


def test_no_reason_gives_an_answer_away():
    answers = [sp.Matrix(w) for w in ([1, 0, 0], [0, 0, 1], [0, 0, 0], [1, 1, 1], [0, 1, 2],
                                      [0, sp.Rational(1, 10), sp.Rational(1, 10)])]
    for omega in answers:
        _, reason = q.traces_circle(omega)
        said = reason.split(" varies by ")[0]   # how far from a circle is no answer
        assert not any(c.isdigit() for c in said) and "radius" not in said, reason
        assert "\n" not in reason and reason.count(".") <= 1   # one sentence


@pytest.mark.parametrize("stated, parts, verdict", [
    (2, {"omega": sp.Matrix([0, 0.1, 0.1])}, True),
    (2.03, {"omega": sp.Matrix([0, 0.1, 0.1])}, True),          # the plot's 2 %
    (1, {"omega": sp.Matrix([0, 1, 2])}, True),
    (1, {"omega": sp.Matrix([0, 0.1, 0.1])}, False),           # the radius
    (3, {"omega": sp.Matrix([0, 0.1, 0.1])}, False),
    (2, {"omega": sp.Matrix([1, 0, 0])}, False),               # no circle, no diameter
    (2, {}, None),                                             # no ω: a person decides
])
def test_the_diameter_is_that_of_the_students_own_circle(stated, parts, verdict):
    accepted, reason = q.diameter_matches(sp.Matrix([[stated]]), parts=parts)
    assert accepted is verdict and reason
