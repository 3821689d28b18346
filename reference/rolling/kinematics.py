"""Montana's contact equations for a finger surface rolling on an object surface.

A finger f touches an object o at one point.  Each surface has a chart and its geometry
(M, K, T, :mod:`reference.rolling.surfaces`); the contact is described by the contact
coordinates u_f = (u_f, v_f) on the finger, u_o = (u_o, v_o) on the object, and the angle ψ
between the two contact frames' x axes.  Montana's frames are related by

    x_o = cos ψ x_f − sin ψ y_f,   y_o = −sin ψ x_f − cos ψ y_f,   n_o = −n_f,

that is, [x_o y_o] = [x_f y_f] R_ψ with R_ψ = [[cos ψ, −sin ψ], [−sin ψ, −cos ψ]] (a reflection:
R_ψ = R_ψᵀ = R_ψ⁻¹).  With no slip (v_x = v_y = 0) and the relative angular velocity
ω = (ω_x, ω_y, ω_z), the contact equations (Montana 1988, eqs 16-20 with v = 0) are

    K̃_o = R_ψ K_o R_ψ
    u̇_f = M_f⁻¹ (K_f + K̃_o)⁻¹ [−ω_y, ω_x]ᵀ
    u̇_o = M_o⁻¹ R_ψ (K_f + K̃_o)⁻¹ [−ω_y, ω_x]ᵀ
    ψ̇   = ω_z + T_f M_f u̇_f + T_o M_o u̇_o.

Sign convention (Montana's own words: "the motion of obj1 relative to obj2", obj1 the one
that rolls): ω is the angular velocity of the finger relative to the object, written in the
finger's contact frame (x_f, y_f, n_f).  For a finger rolling on a fixed object, the finger's
angular velocity in the world is therefore ω_x x_f + ω_y y_f + ω_z n_f, with x_f, y_f, n_f the
finger's chart frame at the contact carried into the world.  This is the mapping under which an
independent rigid-body simulation of a sphere on a plane agrees with these equations
(``tests/reference/test_rolling.py`` integrates both and compares u_f, v_f, u_o, v_o and ψ).
Read as the object's motion relative to the finger, or in the object's frame, ω would move
the contact the other way (wholly, or along y_o), and the two simulations would disagree.

The module gives the rates symbolically (:func:`rolling_rates`), compiles them to plain-float
functions (:func:`numeric_contact`) and integrates with fixed-step RK4 (:func:`rk4`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from reference.rolling.surfaces import Geometry

psi = sp.Symbol("psi", real=True)
"""ψ, the angle from the finger's contact x axis to the object's."""

wx, wy, wz = sp.symbols("wx wy wz", real=True)
"""The relative angular velocity (ω_x, ω_y, ω_z) in the finger's contact frame."""

OMEGA = (wx, wy, wz)


def R_psi(angle: sp.Expr = psi) -> sp.Matrix:
    """Montana's R_ψ = [[cos ψ, −sin ψ], [−sin ψ, −cos ψ]]: the object's contact axes in the
    finger's.  A reflection, its own inverse.

    >>> sp.simplify(R_psi() * R_psi()) == sp.eye(2)
    True
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s], [-s, -c]])


@dataclass(frozen=True)
class ContactRates:
    """The contact coordinates' rates: u̇_f (2x1), u̇_o (2x1) and ψ̇."""

    finger: sp.Matrix
    object: sp.Matrix
    psi: sp.Expr


def rolling_rates(finger: Geometry, obj: Geometry,
                  omega: Sequence[sp.Expr] = OMEGA, angle: sp.Expr = psi) -> ContactRates:
    """Montana's contact equations without slip, for angular velocity ``omega``.

    The two geometries must use different coordinate symbols.  A sphere of radius ρ rolling on
    the plane:

    >>> from reference.rolling.surfaces import geometry, plane, sphere
    >>> uo, vo = sp.symbols('u_o v_o', real=True)
    >>> rates = rolling_rates(geometry(sphere()), geometry(plane((uo, vo))))
    >>> rates.finger.T
    Matrix([[-wy, wx/cos(u)]])
    >>> rates.psi
    -wx*tan(u) + wz
    """
    if set(finger.chart.params) & set(obj.chart.params):
        raise ValueError("the finger and the object need different coordinate symbols")
    w_x, w_y, w_z = omega
    R = R_psi(angle)
    rolling = sp.Matrix([-w_y, w_x])
    relative = (finger.K + R * obj.K * R).applyfunc(sp.simplify)
    if relative.det() == 0:
        raise ValueError("K_f + K̃_o is singular: the surfaces touch along more than a point")
    turn = relative.inv() * rolling
    u_f = (finger.M.inv() * turn).applyfunc(sp.simplify)
    u_o = (obj.M.inv() * R * turn).applyfunc(sp.simplify)
    d_psi = w_z + (finger.T * finger.M * u_f)[0] + (obj.T * obj.M * u_o)[0]
    return ContactRates(u_f, u_o, sp.simplify(d_psi))


State = tuple[float, ...]
"""A contact state (u_f, v_f, u_o, v_o, ψ) in floats."""


@dataclass(frozen=True)
class NumericContact:
    """The contact equations compiled to floats.

    ``rates(state, omega)`` returns (u̇_f, v̇_f, u̇_o, v̇_o, ψ̇) for a state
    (u_f, v_f, u_o, v_o, ψ) and a constant ω; ``feedback`` lists the state entries the rates
    depend on (the others only accumulate); ``finger`` and ``obj`` are the geometries, for
    their charts' domains.
    """

    rates: Callable[[State, Sequence[float]], State]
    feedback: tuple[int, ...]
    finger: Geometry
    obj: Geometry


@lru_cache(maxsize=16)
def numeric_contact(finger: Geometry, obj: Geometry) -> NumericContact:
    """Compile :func:`rolling_rates` of ``finger`` on ``obj`` to a plain-float function.

    >>> from reference.rolling.surfaces import geometry, plane, sphere
    >>> uo, vo = sp.symbols('u_o v_o', real=True)
    >>> contact = numeric_contact(geometry(sphere(1)), geometry(plane((uo, vo))))
    >>> [round(r, 12) + 0.0 for r in contact.rates((0.0, 0.0, 0.0, 0.0, 0.0), (2.0, 0.0, 0.5))]
    [0.0, 2.0, 0.0, -2.0, 0.5]
    >>> contact.feedback  # the sphere's rates depend on u_f and ψ only
    (0, 4)
    """
    rates = rolling_rates(finger, obj)
    state = (*finger.chart.params, *obj.chart.params, psi)
    exprs = [*rates.finger, *rates.object, rates.psi]
    compiled = sp.lambdify((*state, *OMEGA), exprs, modules="math", cse=True)
    depends = set().union(*(e.free_symbols for e in exprs))
    feedback = tuple(i for i, s in enumerate(state) if s in depends)

    def evaluate(point: State, omega: Sequence[float]) -> State:
        return tuple(compiled(*point, *omega))

    return NumericContact(evaluate, feedback, finger, obj)


def rk4_step(f: Callable[[State], State], state: State, h: float) -> State:
    """One classical Runge-Kutta step of ẏ = f(y).

    >>> rk4_step(lambda y: (y[0],), (1.0,), 0.1)[0]  # e^0.1 to fifth order
    1.1051708333333332
    """
    k1 = f(state)
    k2 = f(tuple(s + h / 2 * k for s, k in zip(state, k1)))
    k3 = f(tuple(s + h / 2 * k for s, k in zip(state, k2)))
    k4 = f(tuple(s + h * k for s, k in zip(state, k3)))
    return tuple(s + h / 6 * (a + 2 * b + 2 * c + d)
                 for s, a, b, c, d in zip(state, k1, k2, k3, k4))


def rk4(f: Callable[[State], State], state: State, h: float, steps: int,
        stop: Callable[[State], bool] | None = None) -> list[State]:
    """``steps`` fixed RK4 steps of size ``h`` from ``state``; the states, first included.

    Stops early, after appending it, at the first state for which ``stop`` is true.

    >>> path = rk4(lambda y: (-y[1], y[0]), (1.0, 0.0), 2 * math.pi / 1000, 1000)
    >>> round(path[-1][0], 9), abs(round(path[-1][1], 9))
    (1.0, 0.0)
    """
    path = [tuple(state)]
    for _ in range(steps):
        state = rk4_step(f, state, h)
        path.append(state)
        if stop is not None and stop(state):
            break
    return path


def roll(contact: NumericContact, omega: Sequence[float], state: State, h: float,
         steps: int) -> list[State]:
    """Integrate the contact under constant ``omega``; stops where the finger's or the object's
    chart ends (the last state is then outside its domain) or a rate stops being finite.
    """
    finger, obj = contact.finger.chart, contact.obj.chart

    def rates(point: State) -> State:
        return contact.rates(point, omega)

    def outside(point: State) -> bool:
        return (not all(math.isfinite(p) for p in point)
                or not finger.inside(point[0], point[1]) or not obj.inside(point[2], point[3]))

    return rk4(rates, state, h, steps, stop=outside)
