"""Week 5's reference (Montana 1988): the published forms, the mistake switches, an independent
3D rigid-body check of the contact equations, and the Q6 checker against hostile answers."""

import math

import pytest
import sympy as sp

from reference.rolling import questions as q
from reference.rolling.kinematics import numeric_contact, roll
from reference.rolling.paths import fit_circle
from reference.rolling.surfaces import frame, geometry, plane, sphere

rho, u, v = sp.symbols("rho u v")
wx, wy, wz = sp.symbols("wx wy wz")

# Published forms: Montana's eq 15 for the sphere, and the plane.
EQ15_M = sp.Matrix([[rho, 0], [0, rho * sp.cos(u)]])
EQ15_K = sp.Matrix([[1 / rho, 0], [0, 1 / rho]])
EQ15_T = sp.Matrix([[0, -sp.tan(u) / rho]])
PLANE = {"M": sp.eye(2), "K": sp.zeros(2, 2), "T": sp.zeros(1, 2)}


# Q1, Q2: the published forms, literally ------------------------------------------------------

def test_sphere_is_montanas_eq15_in_its_printed_form():
    assert q.sphere_metric() == EQ15_M
    assert q.sphere_curvature() == EQ15_K
    assert q.sphere_torsion() == EQ15_T


def test_plane_has_unit_metric_and_no_curvature_or_torsion():
    assert q.plane_metric() == PLANE["M"]
    assert q.plane_curvature() == PLANE["K"]
    assert q.plane_torsion() == PLANE["T"]


def test_answers_are_in_plain_symbols_as_students_write_them():
    for value in q.answers().values():
        assert all(s.assumptions0 == {"commutative": True} for s in value.free_symbols)
    assert q.sphere_rolling_rates().free_symbols == {u, wx, wy}


def test_sphere_frame_is_orthonormal_right_handed_and_outward():
    chart = sphere()
    x, y, n = frame(chart)
    for a, b, want in ((x, x, 1), (y, y, 1), (n, n, 1), (x, y, 0), (x, n, 0), (y, n, 0)):
        assert sp.simplify(a.dot(b) - want) == 0
    assert sp.simplify(x.cross(y) - n) == sp.zeros(3, 1)
    assert sp.simplify(n.dot(chart.position) - chart.position.norm()) == 0  # outward


# Q3 ------------------------------------------------------------------------------------------

def test_latitude_geodesic_curvature_from_its_definition():
    assert q.latitude_geodesic_curvature() == -sp.tan(u) / rho
    # Montana's T is the geodesic curvature of the coordinate curves: the v-curve is a latitude
    assert sp.simplify(q.latitude_geodesic_curvature() - q.sphere_torsion()[1]) == 0


def test_equator_is_a_geodesic_and_the_sign_follows_the_turn():
    assert q.latitude_geodesic_curvature().subs(u, 0) == 0
    # u = pi/4 travelled with increasing v turns clockwise seen from outside: negative
    assert q.latitude_geodesic_curvature().subs({u: sp.pi / 4, rho: 1}) == -1


# Q4, Q5 --------------------------------------------------------------------------------------

def test_sphere_rolling_rates():
    assert q.sphere_rolling_rates() == sp.Matrix([-wy, wx / sp.cos(u)])


def test_q5_radius_is_rho_times_wx_over_wz():
    assert q.circle_radius_mm() == 60
    assert q.circle_radius_mm() == q.Q5_RADIUS_MM * q.Q5_OMEGA[0] / q.Q5_OMEGA[2]


# The mistake switches: each changes what it should and nothing else -------------------------

CHANGES = {
    "inward_normal": {
        "Q1K": -EQ15_K,
        "Q3": sp.tan(u) / rho,
        "Q4": sp.Matrix([wy, -wx / sp.cos(u)]),
    },
    "unnormalised_tangents": {
        "Q1K": sp.Matrix([[rho**2 * sp.cos(u), 0], [0, rho**2 * sp.cos(u)**2]]),
        "Q1T": sp.Matrix([[0, -rho * sp.sin(u)]]),
        "Q3": -rho * sp.sin(u),
        "Q4": sp.Matrix([-wy / (rho**3 * sp.cos(u)), wx / (rho**3 * sp.cos(u)**3)]),
        "Q5": sp.Rational(4, 225),
    },
    "metric_without_cos": {
        "Q1M": sp.Matrix([[rho, 0], [0, rho]]),
        "Q4": sp.Matrix([-wy, wx]),
    },
}


def _same(a: sp.Basic, b: sp.Basic) -> bool:
    if isinstance(a, sp.MatrixBase):
        return a.shape == b.shape and sp.simplify(a - b) == sp.zeros(*a.shape)
    return sp.simplify(a - b) == 0


@pytest.mark.parametrize("switch", sorted(CHANGES))
def test_each_switch_changes_what_it_should_and_nothing_else(switch):
    right = q.answers()
    wrong = q.answers(**{switch: True})
    assert set(wrong) == set(right)
    changed = {qid for qid in right if not _same(right[qid], wrong[qid])}
    assert changed == set(CHANGES[switch])
    for qid, value in CHANGES[switch].items():
        assert _same(wrong[qid], value), (qid, wrong[qid])


def test_switches_are_keyword_only_and_default_off():
    with pytest.raises(TypeError):
        q.sphere_metric(True)
    with pytest.raises(TypeError):
        q.answers(no_such_mistake=True)
    assert q.sphere_curvature(inward_normal=False) == EQ15_K


def test_metric_without_cos_only_reads_cosines_of_the_chart_as_one():
    # generally: the plane has no cosine to lose, the sphere loses exactly its cos u
    assert q.plane_metric(metric_without_cos=True) == sp.eye(2)
    assert q.sphere_metric(metric_without_cos=True) == EQ15_M.subs(sp.cos(u), 1)


# The 3D cross-check: a rigid sphere on the plane, integrated without Montana's equations -----

RHO_MM = 15.0
_SPHERE = geometry(sphere(sp.Integer(15)))
_FRAME = sp.lambdify(sphere().params, [list(_SPHERE.x), list(_SPHERE.y), list(_SPHERE.n)],
                     modules="math")
_R0 = (0.0, 0.0, 1.0,   # rows of the body-to-world rotation: the body's +x (the contact at
       0.0, 1.0, 0.0,   # u = v = 0) points down, the chart's x_f = body +z along world +x,
       -1.0, 0.0, 0.0)  # y_f = body -y along world -y: psi = 0 against the plane's (x, y)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _apply(R, x):
    return tuple(sum(R[3 * i + j] * x[j] for j in range(3)) for i in range(3))


def _contact_on_sphere(R):
    """(u, v) of the body point touching the plane: the body direction of world -z."""
    d = (-R[6], -R[7], -R[8])
    return math.asin(max(-1.0, min(1.0, d[2]))), math.atan2(-d[1], d[0])


def _rigid_rates(state, omega):
    """Centre (3) and rotation (9): ω held in the finger's contact frame, carried to the world;
    no slip, so the centre moves with ω × (ρ ẑ); Ṙ = [ω]× R."""
    R = state[3:]
    x, y, n = _FRAME(*_contact_on_sphere(R))
    body = tuple(omega[0] * x[i] + omega[1] * y[i] + omega[2] * n[i] for i in range(3))
    w = _apply(R, body)
    columns = [_cross(w, (R[j], R[3 + j], R[6 + j])) for j in range(3)]
    return _cross(w, (0.0, 0.0, RHO_MM)) + tuple(columns[j][i] for i in range(3)
                                                   for j in range(3))


def _rk4(f, y, h):
    k1 = f(y)
    k2 = f(tuple(a + h / 2 * b for a, b in zip(y, k1)))
    k3 = f(tuple(a + h / 2 * b for a, b in zip(y, k2)))
    k4 = f(tuple(a + h * b for a, b in zip(y, k3)))
    return tuple(a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4))


def _rigid_path(omega, duration, steps):
    """The rigid body's contact states (u_f, v_f, x, y, psi), one per step, first included."""
    state, h = (0.0, 0.0, RHO_MM) + _R0, duration / steps
    states = []
    for k in range(steps + 1):
        if k:
            state = _rk4(lambda s: _rigid_rates(s, omega), state, h)
        R = state[3:]
        uu, vv = _contact_on_sphere(R)
        x_f = _apply(R, _FRAME(uu, vv)[0])
        states.append((uu, vv, state[0], state[1], math.atan2(-x_f[1], x_f[0])))
    return states


def _montana_path(omega, duration, steps):
    contact = numeric_contact(_SPHERE, geometry(plane(q._OBJECT)))
    return roll(contact, omega, (0.0,) * 5, duration / steps, steps)


def _angle(a):
    return abs((a + math.pi) % (2 * math.pi) - math.pi)


@pytest.mark.parametrize("omega, duration", [
    ((2.0, 0.0, 0.5), 4 * math.pi),    # Q5's motion, one full circle
    ((1.0, 0.4, 0.3), 2.0),            # rolling off the equator, towards the pole
    ((-1.0, 0.2, 3.0), 3.0),
])
def test_rigid_body_agrees_with_montanas_equations(omega, duration):
    steps = 1000
    rigid, montana = _rigid_path(omega, duration, steps), _montana_path(omega, duration, steps)
    assert len(montana) == steps + 1
    for r, m in zip(rigid, montana):
        assert abs(r[0] - m[0]) < 1e-6                       # u_f
        assert _angle(r[1] - m[1]) < 1e-6                    # v_f
        assert math.hypot(r[2] - m[2], r[3] - m[3]) < 1e-5   # the contact on the plane
        assert _angle(r[4] - m[4]) < 1e-6                    # psi


def test_rigid_body_measures_q5s_radius():
    rigid = _rigid_path((2.0, 0.0, 0.5), 4 * math.pi, 1000)
    fit = fit_circle([(s[2], s[3]) for s in rigid])
    assert fit.spread < 1e-6
    assert fit.radius == pytest.approx(float(q.circle_radius_mm()), rel=1e-6)
    assert fit.radius == pytest.approx(RHO_MM * 2.0 / 0.5, rel=1e-6)


# Q6: the checked question --------------------------------------------------------------------

def _omega(*entries):
    return sp.Matrix(entries)


@pytest.mark.parametrize("omega, radius", [
    (_omega(2, 0, sp.Rational(1, 2)), "4"),
    (_omega(-1, 0, 3), "0.333"),
    (_omega(2.0, 0.0, 0.5), "4"),
    (_omega(-2, 0, -sp.Rational(1, 2)), "4"),
    (_omega(0, 1, 10), "0.1"),                 # along a meridian: the circle closes first
    (_omega(sp.Float("1e300"), 0, sp.Float("2.5e299")), "4"),
    (_omega(sp.Rational(1, 10**40), 0, sp.Rational(1, 10**40)), "1"),
    (_omega(sp.Rational(1, 10**40), 0, 1), "1e-40"),
    (_omega(1, 0, sp.Rational(1, 10**40)), "1e+40"),
])
def test_checker_accepts_circles(omega, radius):
    assert q.traces_circle(omega) == (True, f"the contact point traces a circle of radius {radius}")


def test_circle_example_is_accepted():
    example = q.circle_example()
    assert example.shape == (3, 1) and all(e.is_Rational for e in example)
    assert q.traces_circle(example)[0]


STRAIGHT = "the contact point travels in a straight line"
SPINS = "the contact point does not move on the plane: the sphere only spins"
POLE = "the contact reaches the sphere's pole, where the chart ends"
STILL = "the sphere does not move at all, so neither does the contact point"
FAR_APART = ("the angular velocities differ by more than 300 orders of magnitude, "
             "more than the check can follow")


@pytest.mark.parametrize("omega, reason", [
    (_omega(1, 0, 0), STRAIGHT),
    (_omega(0, 0, 1), SPINS),
    (_omega(0, 0, 0), STILL),
    (_omega(0.0, -0.0, 0.0), STILL),
    (_omega(1, 1, 1), POLE),
    (_omega(0, 1, 1), POLE),                   # an arc, but the pole comes before it closes
    (_omega(0, 1, 0), POLE),
    (_omega(1, sp.Rational(1, 2), 0), POLE),
    (_omega(sp.Float("1e300"), 0, 0), STRAIGHT),
    (_omega(sp.Rational(1, 10**40), 0, 0), STRAIGHT),
    (_omega(0, 0, sp.Float("1e300")), SPINS),
    (_omega(sp.Float("1e300"), 0, 1), FAR_APART),
    (_omega(1, 0, sp.Float("1e-320")), FAR_APART),
])
def test_checker_rejects_with_a_reason(omega, reason):
    assert q.traces_circle(omega) == (False, reason)


@pytest.mark.parametrize("omega", [
    _omega(2, sp.Rational(1, 10**4), sp.Rational(1, 2)),   # drifts off the equator
    _omega(1, sp.Rational(1, 1000), 1),
    _omega(sp.Rational(1, 1000), 1, 10),                    # a meridian, but not quite
    _omega(1, sp.Rational(1, 1000), 0),
])
def test_checker_rejects_near_circles_that_are_not(omega):
    accepted, reason = q.traces_circle(omega)
    assert not accepted
    assert reason.startswith("the path is not a circle: its distance from the best-fitting "
                             "centre varies by ")


@pytest.mark.parametrize("entry", [sp.nan, sp.oo, -sp.oo, sp.zoo, sp.Float("nan"),
                                   sp.Float("inf"), sp.I, sp.Symbol("a"), sp.pi * sp.I,
                                   sp.sqrt(-1), sp.Symbol("w") + 1])
def test_checker_refuses_what_is_not_a_finite_number(entry):
    accepted, reason = q.traces_circle(_omega(entry, 0, 1))
    assert (accepted, reason) == (False, "ω_x should be a finite real number")


@pytest.mark.parametrize("omega", [sp.Matrix([1, 2]), sp.Matrix([[1, 2, 3], [4, 5, 6]]),
                                   sp.zeros(0, 0), None, "2, 0, 0.5", 3, [1, 2], {"wx": 1},
                                   [float("nan"), 0, 1], [True, False, True]])
def test_checker_refuses_malformed_answers_without_raising(omega):
    accepted, reason = q.traces_circle(omega)
    assert accepted is False and reason


def test_no_reason_gives_an_answer_away():
    answers = [_omega(1, 0, 0), _omega(0, 0, 1), _omega(0, 0, 0), _omega(1, 1, 1),
               _omega(2, sp.Rational(1, 10**4), sp.Rational(1, 2)), _omega(sp.nan, 0, 1)]
    for omega in answers:
        _, reason = q.traces_circle(omega)
        assert "=" not in reason and "should be 0" not in reason
        assert reason.count(".") <= 1 and "\n" not in reason   # one sentence


def test_what_happens_off_the_equator():
    """The docstring's analysis, numerically: u drifts at -ω_y, and with ω_x ≠ 0 the turning
    rate ω_z − ω_x tan u grows, so the path curls tighter as the pole nears."""
    contact = numeric_contact(geometry(sphere(sp.Integer(1))), geometry(plane(q._OBJECT)))
    omega = (1.0, 0.5, 0.2)
    path = roll(contact, omega, (0.0,) * 5, 0.001, 3000)
    for k in (1000, 2000, 3000):
        assert path[k][0] == pytest.approx(-0.5 * k * 0.001, abs=1e-9)
    turning = [contact.rates(path[k], omega)[4] for k in (0, 1000, 2000, 3000)]
    assert turning == sorted(turning) and turning[-1] > 5 * turning[0]
