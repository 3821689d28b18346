"""A unit sphere rolling on the plane, followed as a rigid body, with no chart in its state.

The sphere's state is its rotation R (body to world, 9 floats, row by row) and the point where
it touches the plane (x, y): its centre stands above it, at height 1.  The touching point of
the body is d = Rᵀ(0, 0, −1), the body direction that points down.

The angular velocity ω = (ω_x, ω_y, ω_z) is given, as in Montana's equations, in the sphere's
contact frame: x_f, y_f along the chart's coordinate lines at d and n_f = d, the outward
normal.  For the chart c(u, v) = (cos u cos v, −cos u sin v, sin u):

    x_f = (e_z − (e_z·d) d) / ‖e_z − (e_z·d) d‖    towards the north pole along the meridian
    y_f = d × x_f                                   along the circle of latitude

The world angular velocity is R (ω_x x_f + ω_y y_f + ω_z d); with no slip the centre, and with
it the touching point, moves with Ω × (0, 0, 1), and Ṙ = [Ω]× R.

The chart's frame has no limit at the poles d = ±e_z, but a motion through a pole has one:
along a meridian x_f turns round, pointing back to the pole it just crossed, while the
direction the sphere rolls in does not.  So the frame is carried by continuity: at each step
the sign of (x_f, y_f) is the one that keeps x_f closest to the previous step's, which is the
frame of the chart continued past the pole (u beyond ±π/2, cos u < 0).  Within 1e-3 of a
pole (|cos u| < 1e-3), where the chart's formula loses its digits (its direction is a
difference of nearly equal numbers), the previous step's x_f, made tangent, stands in: exact
for a motion along a meridian, and off by the frame's turn over one step otherwise.  A motion that crosses a pole with ω_x = 0
(along a meridian) therefore goes on as it would anywhere else; one with ω_x ≠ 0 turns its
frame ever faster as it nears the pole (at ω_x tan u), as Montana's ψ̇ says, and winds in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from reference.rolling.kinematics import rk4_step

Vector = tuple[float, float, float]

START = (0.0, 0.0, 1.0,
         0.0, 1.0, 0.0,
         -1.0, 0.0, 0.0)
"""The starting rotation: the body's +x (the chart's u = v = 0) points down, so the sphere
touches the plane at u = v = 0; x_f (the body's +z) lies along the world's +x and y_f (the
body's −y) along the world's −y, which is ψ = 0 against the plane's chart (x, y)."""

POLE = 1e-3
"""Where |cos u| is below this, the previous frame, made tangent, stands in for the chart's."""


def _cross(a: Sequence[float], b: Sequence[float]) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _unit(a: Sequence[float]) -> Vector:
    size = math.sqrt(_dot(a, a))
    return (a[0] / size, a[1] / size, a[2] / size)


def touching(rotation: Sequence[float]) -> Vector:
    """The body's unit direction that points down: the sphere's point on the plane."""
    return _unit((-rotation[6], -rotation[7], -rotation[8]))


def contact_frame(d: Vector, previous: Vector) -> tuple[Vector, Vector]:
    """(x_f, y_f) in the body at the touching direction ``d``, continued from the frame
    whose x_f was ``previous``.

    >>> [c + 0.0 for v in contact_frame((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)) for c in v]
    [0.0, 0.0, 1.0, 0.0, -1.0, 0.0]
    >>> [c + 0.0 for c in contact_frame((1.0, 0.0, 0.0), (0.0, 0.0, -1.0))[0]]   # past a pole
    [0.0, 0.0, -1.0]
    """
    north = (-d[2] * d[0], -d[2] * d[1], 1.0 - d[2] * d[2])
    if math.sqrt(_dot(north, north)) < POLE:
        north = tuple(p - _dot(previous, d) * c for p, c in zip(previous, d))
    x = _unit(north)
    if _dot(x, previous) < 0:
        x = (-x[0], -x[1], -x[2])
    return x, _cross(d, x)


def _rates(state: Sequence[float], omega: Sequence[float], previous: Vector
           ) -> tuple[float, ...]:
    rotation = state[2:]
    d = touching(rotation)
    x, y = contact_frame(d, previous)
    body = tuple(omega[0] * x[i] + omega[1] * y[i] + omega[2] * d[i] for i in range(3))
    spin = tuple(_dot(rotation[3 * i:3 * i + 3], body) for i in range(3))  # R · body
    centre = _cross(spin, (0.0, 0.0, 1.0))
    columns = [_cross(spin, (rotation[j], rotation[3 + j], rotation[6 + j])) for j in range(3)]
    return (centre[0], centre[1], *(columns[j][i] for i in range(3) for j in range(3)))


def roll(omega: Sequence[float], duration: float, steps: int) -> list[tuple[float, float]]:
    """The touching point on the plane, at each of ``steps`` RK4 steps over ``duration``,
    the start included, for constant ``omega`` in the contact frame.

    >>> path = roll((0.0, 1.0, 0.0), 1.0, 100)   # ω_y rolls the contact along −x
    >>> [round(c, 9) + 0.0 for c in path[-1]]
    [-1.0, 0.0]
    """
    state: tuple[float, ...] = (0.0, 0.0, *START)
    previous = contact_frame(touching(START), (0.0, 0.0, 1.0))[0]
    h = duration / steps
    path = [(0.0, 0.0)]
    for _ in range(steps):
        state = rk4_step(lambda s: _rates(s, omega, previous), state, h)
        previous = contact_frame(touching(state[2:]), previous)[0]
        path.append((state[0], state[1]))
    return path
