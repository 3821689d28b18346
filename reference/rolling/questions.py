"""Week 5's answers, as the course asks them: a sphere, and a sphere rolling on a plane.

- Q1    the sphere's metric M and torsion T (Montana's eq 15), with the curvature K that the
        course's derivation script already computes (checked, not scored); each comes with
        the script's intermediate steps (``normpu``, ``normpvpos``, ``xu``, ``yu``, ``zu``,
        ``xuu``, ``xuv``, ``Tb``), so that a wrong answer's first wrong step can be named
- Q2.1  (written) the path of the contact with only ω_x: a straight line
- Q2.2  angular velocities for which the contact traces a circle, judged by rolling the sphere
        as a rigid body (:mod:`reference.rolling.rigid`): :func:`circle_example` is the
        course's example and :func:`traces_circle` judges any; the circle's diameter, judged
        against the student's own ω by :func:`diameter_matches`
- Q2.3  (written) why the paths for ω_y = 0 and ω_x = 0 differ

Q1's functions take three keyword-only switches, each a known mistake (documented in
:mod:`reference.rolling.surfaces`): ``inward_normal``, ``unnormalised_tangents`` and
``metric_without_cos``.  The answers are handed out in plain symbols named as the course's
script names them (``R``, ``u``, ``v``); the derivations use the same names with assumptions
(R > 0, u real).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import sympy as sp

from reference.rolling import rigid, surfaces
from reference.rolling.paths import extent, fit_circle, straightness
from reference.rolling.surfaces import Geometry, geometry, sphere

R, u, v = sp.symbols("R u v")
"""The plain symbols of the course's derivation script: radius, latitude, longitude."""

_PLAIN = {surfaces.rho: R, surfaces.u: u, surfaces.v: v}

MISTAKES = ("inward_normal", "unnormalised_tangents", "metric_without_cos")
"""The keyword switches of Q1."""


def _plain(value: sp.Basic) -> sp.Basic:
    """``value`` with the derivation's assumption-carrying symbols replaced by plain ones."""
    if isinstance(value, sp.MatrixBase):
        return sp.Matrix(sp.ImmutableMatrix(value).xreplace(_PLAIN))
    return value.xreplace(_PLAIN)


# Q1 ------------------------------------------------------------------------------------------

LENGTHS = ("normpu", "normpvpos")
FRAME = (*LENGTHS, "xu", "yu")


@dataclass(frozen=True)
class Derived:
    """An answer of Q1 with the steps of the course's derivation that lead to it: ``uses``
    names those it is computed from (M only from the lengths, T not from the normal)."""

    answer: sp.Matrix
    geometry: Geometry
    uses: tuple[str, ...]

    def steps(self) -> dict[str, list[sp.Basic]]:
        """The derivation script's intermediates it uses, by step id, in plain symbols.

        >>> sorted(sphere_metric().steps())
        ['normpu', 'normpvpos']
        """
        g = self.geometry
        a, b = g.chart.params
        every = {"normpu": g.length_u, "normpvpos": g.length_v, "xu": g.x, "yu": g.y,
                 "zu": g.n, "xuu": g.x.diff(a), "xuv": g.x.diff(b), "Tb": g.frame_twist}
        return {key: [_plain(every[key])] for key in self.uses}


def _sphere(**switches: bool) -> Geometry:
    return geometry(sphere(), **switches)


def sphere_metric(*, inward_normal: bool = False, unnormalised_tangents: bool = False,
                  metric_without_cos: bool = False) -> Derived:
    """Q1: the sphere's metric M = diag(‖c_u‖, ‖c_v‖).

    >>> sphere_metric().answer
    Matrix([
    [R,        0],
    [0, R*cos(u)]])
    """
    g = _sphere(inward_normal=inward_normal, unnormalised_tangents=unnormalised_tangents,
                metric_without_cos=metric_without_cos)
    return Derived(_plain(g.M), g, LENGTHS)


def sphere_curvature(*, inward_normal: bool = False, unnormalised_tangents: bool = False,
                     metric_without_cos: bool = False) -> Derived:
    """Q1: the sphere's curvature K = [x y]ᵀ [n_u/‖c_u‖  n_v/‖c_v‖] (the script's ``Kmat``).

    >>> sphere_curvature().answer
    Matrix([
    [1/R,   0],
    [  0, 1/R]])
    >>> sphere_curvature(inward_normal=True).answer[0, 0]
    -1/R
    """
    g = _sphere(inward_normal=inward_normal, unnormalised_tangents=unnormalised_tangents,
                metric_without_cos=metric_without_cos)
    return Derived(_plain(g.K), g, (*FRAME, "zu"))


def sphere_torsion(*, inward_normal: bool = False, unnormalised_tangents: bool = False,
                   metric_without_cos: bool = False) -> Derived:
    """Q1: the sphere's torsion T = yᵀ [x_u/‖c_u‖  x_v/‖c_v‖] (1x2).

    >>> sphere_torsion().answer
    Matrix([[0, -tan(u)/R]])
    >>> sphere_torsion().steps()["Tb"][0]
    Matrix([
    [-cos(u)*cos(v)/R, sin(v)*tan(u)/R],
    [ sin(v)*cos(u)/R, cos(v)*tan(u)/R],
    [       -sin(u)/R,               0]])
    """
    g = _sphere(inward_normal=inward_normal, unnormalised_tangents=unnormalised_tangents,
                metric_without_cos=metric_without_cos)
    return Derived(_plain(g.T), g, (*FRAME, "xuu", "xuv", "Tb"))


# Q2.2 ----------------------------------------------------------------------------------------

WINDOW_STEPS = 1000
"""RK4 steps over the time of one turn of the path."""
STEP_BUDGET = 4000
"""The most steps a check takes: a circle too slow to close within them is judged on its arc."""
LARGEST_STEP = 0.03
"""The largest RK4 step, in time units where ω's largest entry is 1 (radians of rolling)."""
CIRCLE_TOLERANCE = 1e-6
"""Largest accepted spread of the points' distances from the fitted centre, relative."""
STRAIGHT_TOLERANCE = 1e-9
"""Largest distance from the best-fitting line, relative to the path's extent, of a line."""
SMALLEST_RATIO = sp.Float("1e-300")
"""Nonzero entries smaller than this times the largest are beyond what floats can follow."""
DIAMETER_TOLERANCE = 0.02
"""Q2.2: a stated diameter within this fraction of the circle's is the circle's."""

_NAMES = ("ω_x", "ω_y", "ω_z")


def _read_omega(omega: object) -> list[sp.Expr] | str:
    """Three finite real sympy numbers from a student's answer, or why not (a sentence)."""
    if isinstance(omega, sp.MatrixBase):
        if omega.shape not in ((3, 1), (1, 3)):
            return ("the answer should be three angular velocities, "
                    f"not a {omega.rows}x{omega.cols} matrix")
        entries = list(omega)
    elif isinstance(omega, (list, tuple)):
        if len(omega) != 3:
            return f"the answer should be three angular velocities, not {len(omega)}"
        entries = list(omega)
    else:
        return "the answer should be three angular velocities (ω_x, ω_y, ω_z)"
    numbers = []
    for name, entry in zip(_NAMES, entries):
        if isinstance(entry, bool):
            entry = None
        elif isinstance(entry, int):
            entry = sp.Integer(entry)
        elif isinstance(entry, float):
            entry = sp.Float(entry) if math.isfinite(entry) else None
        if (isinstance(entry, sp.Expr) and entry.is_number and entry.is_real
                and not isinstance(entry, sp.Rational)):
            entry = sp.N(entry, 20)  # sqrt(2), pi: 20 digits are plenty to roll with
        if not isinstance(entry, (sp.Rational, sp.Float)) or not entry.is_finite:
            return f"{name} should be a finite real number"
        numbers.append(entry)
    return numbers


@dataclass(frozen=True)
class Path:
    """What rolling with a student's ω drew: a circle (its ``radius``, in sphere radii), or
    None with the ``reason`` it is not one."""

    radius: float | None
    reason: str


def path_of(omega: object) -> Path:
    """Roll a unit sphere from u = v = 0, ψ = 0 with constant ω (in its contact frame) and
    judge the contact's path on the plane.

    How.  The rates are linear in ω, so scaling ω by c > 0 only rescales time: ω is first
    divided (exactly, in sympy) by its largest entry's size, which makes huge and tiny answers
    alike.  The contact's heading turns at ψ̇ = ω_z − ω_x tan u, so a circle closes in
    2π/|ω_z|: that is the time followed (2π if ω_z = 0), in 1000 RK4 steps of at most 0.03,
    and at most 4000 (a circle slower to close is judged on the arc they follow).  The path
    is then a point (the sphere only spins), a line, or points on one circle (each distance
    from the fitted centre within 1e-6 of the radius), else not a circle.

    What happens (the tests check it against Montana's equations).  With ω_y = 0 the contact
    stays on the sphere's equator, ψ̇ = ω_z and the path is a circle of radius |ω_x/ω_z|;
    with ω_x = 0 it runs along a meridian, through the poles, ψ̇ = ω_z again, and the circle
    has radius |ω_y/ω_z|; with both nonzero the turning rate changes with the latitude and
    the path is no circle.  With ω_z = 0 it is a line.

    >>> round(path_of(sp.Matrix([0, sp.Rational(1, 10), sp.Rational(1, 10)])).radius, 6)
    1.0
    >>> path_of(sp.Matrix([1, 0, 0]))
    Path(radius=None, reason='the contact point travels in a straight line')
    """
    numbers = _read_omega(omega)
    if isinstance(numbers, str):
        return Path(None, numbers)
    largest = max(abs(n) for n in numbers)
    if largest == 0:
        return Path(None, "the sphere does not move at all, so neither does the contact point")
    ratios = [n / largest for n in numbers]
    if any(r != 0 and abs(r) < SMALLEST_RATIO for r in ratios):
        return Path(None, "the angular velocities differ by more than 300 orders of magnitude, "
                          "more than the check can follow")
    w = tuple(float(r) for r in ratios)
    window = 2 * math.pi / (abs(w[2]) if w[2] else 1.0)
    step = min(window / WINDOW_STEPS, LARGEST_STEP)
    steps = min(STEP_BUDGET, math.ceil(window / step - 1e-9))
    points = rigid.roll(w, steps * step, steps)
    if extent(points) == 0:
        return Path(None, "the contact point does not move on the plane: the sphere only spins")
    if straightness(points) <= STRAIGHT_TOLERANCE:
        return Path(None, "the contact point travels in a straight line")
    fit = fit_circle(points)
    if fit is None:
        return Path(None, "the contact point travels in a straight line")
    if fit.spread > CIRCLE_TOLERANCE:
        percent = 100 * fit.spread  # (two digits, never as a power of ten: 190%, not 1.9e+02%)
        shown = f"{percent:.2g}" if percent < 10 else f"{percent:.0f}"
        return Path(None, "the path is not a circle: its distance from the best-fitting centre "
                          f"varies by {shown}%")
    return Path(fit.radius, "")  # a scaled ω draws the same path, faster


def traces_circle(omega: object) -> tuple[bool, str]:
    """Q2.2: does constant ω make the contact point trace a circle on the plane?  Returns
    (accepted, reason), the reason one sentence that gives no right answer away (not even
    the circle's size, which the diameter part asks for).

    >>> traces_circle(sp.Matrix([0, 1, 2]))
    (True, 'the contact point traces a circle')
    >>> traces_circle(sp.Matrix([1, 0, 0]))
    (False, 'the contact point travels in a straight line')
    """
    path = path_of(omega)
    if path.radius is None:
        return False, path.reason
    return True, "the contact point traces a circle"


def circle_example() -> sp.Matrix:
    """Q2.2: the course's example, ω = (0, 0.1, 0.1): rolling about y_f moves the contact
    along a meridian, where the frame does not twist, and the spin ω_z turns its heading at a
    constant rate.

    >>> circle_example().T
    Matrix([[0, 1/10, 1/10]])
    """
    example = sp.Matrix([0, sp.Rational(1, 10), sp.Rational(1, 10)])
    accepted, reason = traces_circle(example)
    if not accepted:
        raise AssertionError(f"the course's example is rejected: {reason}")
    return example


def circle_diameter() -> sp.Float:
    """Q2.2: the diameter of :func:`circle_example`'s circle, in sphere radii, as rolled.

    >>> print(f"{circle_diameter():.6f}")
    2.000000
    """
    return sp.Float(2 * path_of(circle_example()).radius, 15)


def diameter_matches(value: Any, *, parts: Mapping[str, Any]) -> tuple[bool | None, str]:
    """Q2.2's checker of the diameter a student states: that of the circle their own ω
    (part ``omega``) draws on the unit sphere of the course's script, within 2%.

    >>> diameter_matches(sp.Matrix([[2]]), parts={"omega": circle_example()})
    (True, 'it is the diameter of the circle your ω draws')
    >>> diameter_matches(sp.Matrix([[3]]), parts={"omega": circle_example()})
    (False, 'the circle your ω draws has another diameter')
    >>> diameter_matches(sp.Matrix([[2]]), parts={})
    (None, 'no ω was found, so the diameter cannot be checked against its circle')
    """
    if "omega" not in parts:
        return None, "no ω was found, so the diameter cannot be checked against its circle"
    path = path_of(parts["omega"])
    if path.radius is None:
        return False, f"your ω draws no circle, so it has no diameter: {path.reason}"
    stated = float(value[0])
    if math.isclose(stated, 2 * path.radius, rel_tol=DIAMETER_TOLERANCE):
        return True, "it is the diameter of the circle your ω draws"
    if math.isclose(stated, path.radius, rel_tol=DIAMETER_TOLERANCE):
        return False, "that is the radius of the circle your ω draws, not its diameter"
    return False, "the circle your ω draws has another diameter"
