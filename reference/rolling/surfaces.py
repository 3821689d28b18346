"""Montana's local geometry of a surface: metric, curvature and torsion from a chart.

For an orthogonal chart c(u, v) of a surface (Montana 1988, section 2):

    x = c_u / ‖c_u‖,   y = c_v / ‖c_v‖,   n = x × y          the normalised Gauss frame
    M = diag(‖c_u‖, ‖c_v‖)                                   the metric
    K = [x y]ᵀ [n_u/‖c_u‖  n_v/‖c_v‖]                         the curvature form
    T = yᵀ [x_u/‖c_u‖  x_v/‖c_v‖]                             the torsion form

K is how fast the normal turns per unit length along each coordinate curve, T how fast the
frame twists about the normal, which is the geodesic curvature of the coordinate curves.

Every quantity is computed from the chart and simplified on the chart's domain: a chart carries
the facts that hold there (for the sphere, cos u > 0 on -π/2 < u < π/2), so that
sqrt(ρ²cos²u) is ρ cos u and the results come out in the paper's form (eq 15 for the sphere).

Three student mistakes can be injected, each a keyword switch:

``inward_normal``
    n = y × x: the normal points into the body.  K changes sign; M and T do not involve n.
``unnormalised_tangents``
    x = c_u and y = c_v, not divided by their lengths, and n = x × y as the formula then gives
    (of length ‖c_u‖‖c_v‖).  The divisions written into K and T themselves (n_u/‖c_u‖, ...)
    are kept: a student copying the formulas keeps what is printed and forgets only to
    normalise the tangents.  M is unchanged: it is made of the lengths, not of x and y.
``metric_without_cos``
    every cosine of a chart coordinate in the entries of M is read as 1 (the sphere's latitude
    circles all taken as long as the equator: M = diag(ρ, ρ)).  Only M changes; the frame,
    K and T keep the true lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import sympy as sp

u, v = sp.symbols("u v", real=True)
"""The chart coordinates (real)."""

rho = sp.Symbol("rho", positive=True)
"""The sphere's radius ρ > 0."""


@dataclass(frozen=True)
class Chart:
    """A surface chart: the position c(u, v) and what holds on its domain.

    ``facts`` are sympy assumptions (``sp.Q``) true on the whole domain, used to simplify;
    ``bounds`` gives, per coordinate, the open interval (lo, hi) the domain allows, or None;
    ``edge`` names where the chart ends, for messages.
    """

    name: str
    position: sp.ImmutableMatrix
    params: tuple[sp.Symbol, sp.Symbol]
    facts: tuple[sp.Basic, ...] = ()
    bounds: tuple[tuple[sp.Expr, sp.Expr] | None, tuple[sp.Expr, sp.Expr] | None] = (None, None)
    edge: str = "the edge of the chart"

    @cached_property
    def float_bounds(self) -> tuple[tuple[float, float], ...]:
        """``bounds`` in floats, ±inf where a coordinate is unbounded."""
        return tuple((-math.inf, math.inf) if b is None else (float(b[0]), float(b[1]))
                     for b in self.bounds)

    def inside(self, *point: float) -> bool:
        """True if the point (u, v), floats, lies in the chart's open domain.

        >>> sphere().inside(1.5, 0.0), sphere().inside(1.6, 0.0)
        (True, False)
        """
        return all(lo < value < hi for (lo, hi), value in zip(self.float_bounds, point))


def sphere(radius: sp.Expr = rho, params: tuple[sp.Symbol, sp.Symbol] = (u, v)) -> Chart:
    """The sphere c(u, v) = ρ (cos u cos v, −cos u sin v, sin u), −π/2 < u < π/2.

    u is the latitude, v the longitude measured clockwise about z; the outward normal is
    c/ρ.  The chart ends at the poles u = ±π/2, where ‖c_v‖ = ρ cos u vanishes.

    >>> sphere().position.T
    Matrix([[rho*cos(u)*cos(v), -rho*sin(v)*cos(u), rho*sin(u)]])
    """
    a, b = params
    position = radius * sp.ImmutableMatrix([sp.cos(a) * sp.cos(b), -sp.cos(a) * sp.sin(b),
                                            sp.sin(a)])
    return Chart("sphere", position, (a, b), facts=(sp.Q.positive(sp.cos(a)),),
                 bounds=((-sp.pi / 2, sp.pi / 2), None), edge="the sphere's pole")


def plane(params: tuple[sp.Symbol, sp.Symbol] = (u, v)) -> Chart:
    """The plane z = 0, c(u, v) = (u, v, 0), normal +z.

    >>> plane().position.T
    Matrix([[u, v, 0]])
    """
    a, b = params
    return Chart("plane", sp.ImmutableMatrix([a, b, 0]), (a, b))


def on_domain(expr: sp.Expr, chart: Chart) -> sp.Expr:
    """Simplify ``expr`` using what holds on the chart's domain (e.g. |cos u| = cos u).

    >>> on_domain(sp.sqrt(rho**2 * sp.cos(u)**2), sphere())
    rho*cos(u)
    """
    simpler = sp.simplify(expr)
    for fact in chart.facts:
        simpler = sp.refine(simpler, fact)
    return sp.simplify(simpler)


def _on_domain(matrix: sp.Matrix, chart: Chart) -> sp.Matrix:
    return matrix.applyfunc(lambda e: on_domain(e, chart))


@dataclass(frozen=True)
class Geometry:
    """A chart's Gauss frame and Montana's M, K, T, all simplified on the chart's domain.

    ``length_u``, ``length_v`` are ‖c_u‖, ‖c_v‖.  ``x``, ``y``, ``n`` are the frame actually
    used (unnormalised, or with the normal flipped, under the corresponding mistake).
    """

    chart: Chart
    c_u: sp.Matrix
    c_v: sp.Matrix
    length_u: sp.Expr
    length_v: sp.Expr
    x: sp.Matrix
    y: sp.Matrix
    n: sp.Matrix
    normal_turn: sp.Matrix  # [n_u/‖c_u‖  n_v/‖c_v‖], 3x2
    frame_twist: sp.Matrix  # [x_u/‖c_u‖  x_v/‖c_v‖], 3x2
    M: sp.Matrix
    K: sp.Matrix
    T: sp.Matrix


def lengths(chart: Chart) -> tuple[sp.Matrix, sp.Matrix, sp.Expr, sp.Expr]:
    """c_u, c_v and their lengths ‖c_u‖, ‖c_v‖ (an orthogonal chart is required).

    >>> lengths(sphere())[2:]
    (rho, rho*cos(u))
    """
    a, b = chart.params
    c_u, c_v = chart.position.diff(a), chart.position.diff(b)
    if on_domain(c_u.dot(c_v), chart) != 0:
        raise ValueError(f"the {chart.name} chart is not orthogonal: c_u·c_v ≠ 0")
    return (c_u, c_v, on_domain(sp.sqrt(c_u.dot(c_u)), chart),
            on_domain(sp.sqrt(c_v.dot(c_v)), chart))


def metric(chart: Chart, *, metric_without_cos: bool = False) -> sp.Matrix:
    """M = diag(‖c_u‖, ‖c_v‖).

    ``metric_without_cos`` reads every cosine of a chart coordinate in M as 1.

    >>> metric(sphere())
    Matrix([
    [rho,          0],
    [  0, rho*cos(u)]])
    >>> metric(sphere(), metric_without_cos=True)
    Matrix([
    [rho,   0],
    [  0, rho]])
    """
    _, _, length_u, length_v = lengths(chart)
    M = sp.diag(length_u, length_v)
    if metric_without_cos:
        def cosine_of_coordinate(e: sp.Basic) -> bool:
            return isinstance(e, sp.cos) and e.has(*chart.params)
        M = M.applyfunc(lambda e: e.replace(cosine_of_coordinate, lambda _: sp.Integer(1)))
    return M


def frame(chart: Chart, *, inward_normal: bool = False,
          unnormalised_tangents: bool = False) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """The frame (x, y, n): x = c_u/‖c_u‖, y = c_v/‖c_v‖, n = x × y.

    >>> x, y, n = frame(sphere())
    >>> n.T
    Matrix([[cos(u)*cos(v), -sin(v)*cos(u), sin(u)]])
    """
    c_u, c_v, length_u, length_v = lengths(chart)
    if unnormalised_tangents:
        x, y = c_u, c_v
    else:
        x, y = c_u / length_u, c_v / length_v
    n = y.cross(x) if inward_normal else x.cross(y)
    return _on_domain(x, chart), _on_domain(y, chart), _on_domain(n, chart)


@lru_cache(maxsize=64)
def geometry(chart: Chart, *, inward_normal: bool = False, unnormalised_tangents: bool = False,
             metric_without_cos: bool = False) -> Geometry:
    """The frame and M, K, T of ``chart``, with any of the three mistakes injected.

    Cached: the matrices are immutable and shared between callers.

    >>> g = geometry(sphere())
    >>> g.K, g.T
    (Matrix([
    [1/rho,     0],
    [    0, 1/rho]]), Matrix([[0, -tan(u)/rho]]))
    >>> geometry(plane()).K == sp.zeros(2, 2)
    True
    """
    a, b = chart.params
    c_u, c_v, length_u, length_v = lengths(chart)
    x, y, n = frame(chart, inward_normal=inward_normal,
                    unnormalised_tangents=unnormalised_tangents)
    normal_turn = _on_domain(sp.Matrix.hstack(n.diff(a) / length_u, n.diff(b) / length_v),
                             chart)
    K = _on_domain(sp.Matrix.hstack(x, y).T * normal_turn, chart)
    frame_twist = _on_domain(sp.Matrix.hstack(x.diff(a) / length_u, x.diff(b) / length_v),
                             chart)
    T = _on_domain(y.T * frame_twist, chart)
    M = metric(chart, metric_without_cos=metric_without_cos)
    fixed = sp.ImmutableMatrix
    return Geometry(chart, fixed(c_u), fixed(c_v), length_u, length_v, fixed(x), fixed(y),
                    fixed(n), fixed(normal_turn), fixed(frame_twist), fixed(M), fixed(K),
                    fixed(T))
