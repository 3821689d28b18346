"""Q1's grasp: a block of width 2 held left and right by two point contacts with friction.

Each finger touches the block at a point p_i, pushing along the inward unit normal n_i, with
the tangent t_i a quarter turn from it; the finger frames are aligned with the body, so a
finger force is written (fx_i, fy_i) in the body's axes.  The four finger-force components
f = (fx1, fy1, fx2, fy2) give the body wrench and a measure of the squeeze, the internal
force, through one 4x4 matrix Gᵀ:

    fxb = fx1 + fx2,   fyb = fy1 + fy2,   mzb = Σ p_i × f_i,   fint = a row that squeezes.

The internal force can be measured two ways:

``"mean"``  the linear mapping: fint = (n_1·f_1 + n_2·f_2)/2, the mean of the inward
            components.  One Gᵀ serves every load.
``"min"``   Yoshikawa and Nagai's: fint = min(n_1·f_1, n_2·f_2), the smaller inward
            component.  It is not linear; it is the mapping Gᵀ_i whose last row is n_i on
            finger i alone, for the finger i whose inward component is the smaller.

Under an external force of size 1 in the direction θ, the fingers hold the body still:
(fxb, fyb, mzb) = −(cos θ, sin θ, 0).  Then f = G⁻ᵀ (fxb, fyb, mzb, fint) is linear in fint,
and a finger slips where its tangential component exceeds μ times its inward one.  The least
internal force that holds the block for every θ is the largest, over θ, of the least fint that
holds it at θ; both are computed here exactly per θ (a one-variable linear program) and the
largest found by a sweep of θ refined by a bounded search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import minimize_scalar


@dataclass(frozen=True)
class Contact:
    """A point contact: where it touches and the inward unit normal it pushes along."""

    point: tuple[float, float]
    inward: tuple[float, float]

    @property
    def tangent(self) -> tuple[float, float]:
        """The inward normal turned a quarter turn anticlockwise."""
        nx, ny = self.inward
        return (-ny, nx)


BLOCK = (Contact((-1.0, 0.0), (1.0, 0.0)), Contact((1.0, 0.0), (-1.0, 0.0)))
"""The course's block of width 2: finger 1 on the left, finger 2 on the right."""
MU = 0.5
"""The coefficient of friction at both contacts."""
FEXT = 1.0
"""The size of the external force, swept over every direction."""
RULES = ("mean", "min")
SWEEP = 720
"""Directions θ in the sweep before the refinement."""


def grasp_matrix(contacts: tuple[Contact, ...] = BLOCK, squeeze: str | int = "mean"
                 ) -> np.ndarray:
    """Gᵀ: finger forces (fx1, fy1, fx2, fy2) to (fxb, fyb, mzb, fint).

    ``squeeze`` is ``"mean"`` for the linear mapping or a finger's index for the row of
    Yoshikawa-Nagai's mapping in which that finger's inward component is the internal force.

    >>> grasp_matrix() + 0.0
    array([[ 1. ,  0. ,  1. ,  0. ],
           [ 0. ,  1. ,  0. ,  1. ],
           [ 0. , -1. ,  0. ,  1. ],
           [ 0.5,  0. , -0.5,  0. ]])
    >>> (grasp_matrix(squeeze=0)[3] + 0.0).tolist(), (grasp_matrix(squeeze=1)[3] + 0.0).tolist()
    ([1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0])
    """
    rows = np.zeros((4, 2 * len(contacts)))
    for i, contact in enumerate(contacts):
        (x, y), (nx, ny) = contact.point, contact.inward
        rows[:, 2 * i:2 * i + 2] = [[1, 0], [0, 1], [-y, x], [0, 0]]
        if squeeze == "mean":
            rows[3, 2 * i:2 * i + 2] = [nx / len(contacts), ny / len(contacts)]
        elif squeeze == i:
            rows[3, 2 * i:2 * i + 2] = [nx, ny]
    return rows


@lru_cache(maxsize=16)
def mappings(rule: str, contacts: tuple[Contact, ...] = BLOCK) -> tuple[np.ndarray, ...]:
    """The inverses G⁻ᵀ a rule may use: one for ``"mean"``, one per finger for ``"min"``.

    >>> mappings("mean")[0] @ np.array([0, 0, 0, 1.0])
    array([ 1.,  0., -1.,  0.])
    """
    if rule not in RULES:
        raise ValueError(f"the rule is one of {RULES}, not {rule!r}")
    squeezes = ["mean"] if rule == "mean" else list(range(len(contacts)))
    return tuple(np.linalg.inv(grasp_matrix(contacts, s)) for s in squeezes)


def body_wrench(theta: float) -> np.ndarray:
    """What the fingers must apply to hold the body against the external force at θ."""
    return -FEXT * np.array([math.cos(theta), math.sin(theta), 0.0])


def _components(forces: np.ndarray, contacts: tuple[Contact, ...]
                ) -> tuple[np.ndarray, np.ndarray]:
    """Each finger's inward and tangential component of ``forces`` (fx1, fy1, ...)."""
    pairs = forces.reshape(-1, 2)
    normal = np.array([pairs[i] @ c.inward for i, c in enumerate(contacts)])
    tangential = np.array([pairs[i] @ c.tangent for i, c in enumerate(contacts)])
    return normal, tangential


def _least_squeeze(inverse: np.ndarray, finger: int | None, theta: float, mu: float,
                   contacts: tuple[Contact, ...]) -> float:
    """The least fint, under one mapping, that holds the body at θ without a slip (inf if
    none does).  ``finger`` is the min rule's finger, whose inward component must then be the
    smaller one for the mapping to be the rule's."""
    base = inverse @ np.append(body_wrench(theta), 0.0)   # f = base + fint * per
    per = inverse[:, 3]
    n_base, t_base = _components(base, contacts)
    n_per, t_per = _components(per, contacts)
    rows = []                                              # each row: c * fint <= d
    for i in range(len(contacts)):
        for sign in (1.0, -1.0):                           # ±t <= mu * n
            rows.append((sign * t_per[i] - mu * n_per[i], mu * n_base[i] - sign * t_base[i]))
    if finger is not None:
        for other in range(len(contacts)):
            if other != finger:
                rows.append((n_per[finger] - n_per[other], n_base[other] - n_base[finger]))
    low, high = 0.0, math.inf
    for c, d in rows:
        if abs(c) < 1e-12:
            if d < -1e-12:
                return math.inf
        elif c < 0:
            low = max(low, d / c)
        else:
            high = min(high, d / c)
    return float(low) if low <= high + 1e-12 else math.inf


def least_squeeze_at(theta: float, rule: str = "mean", mu: float = MU,
                     contacts: tuple[Contact, ...] = BLOCK) -> float:
    """The least internal force that holds the body against the external force at θ.

    >>> round(least_squeeze_at(math.atan2(2, 1)), 6), round(math.sqrt(5) / 2, 6)
    (1.118034, 1.118034)
    >>> least_squeeze_at(math.pi / 2, "min")
    1.0
    """
    inverses = mappings(rule, contacts)
    fingers = [None] if rule == "mean" else range(len(contacts))
    return min(_least_squeeze(inv, k, theta, mu, contacts) for inv, k in zip(inverses, fingers))


def finger_forces(theta: float, fint: float, rule: str = "mean",
                  contacts: tuple[Contact, ...] = BLOCK) -> np.ndarray:
    """(fx1, fy1, fx2, fy2) holding the body at θ with internal force ``fint``.

    >>> finger_forces(0.0, 1.0, "min").tolist()   # the right finger is squeezed least
    [1.0, 0.0, -2.0, 0.0]
    """
    inverses = mappings(rule, contacts)
    if rule == "mean":
        return inverses[0] @ np.append(body_wrench(theta), fint)
    for inverse in inverses:          # the mapping whose finger is the one squeezed least
        forces = inverse @ np.append(body_wrench(theta), fint)
        normal, _ = _components(forces, contacts)
        if normal.min() >= fint - 1e-12:
            return forces
    raise AssertionError("no finger's inward component is the smallest")


def slips(forces: np.ndarray, mu: float = MU,
          contacts: tuple[Contact, ...] = BLOCK) -> np.ndarray:
    """For each finger, whether its tangential component exceeds μ times its inward one.

    >>> slips(finger_forces(math.pi / 2, 0.9, "min")).tolist()
    [True, True]
    """
    normal, tangential = _components(forces, contacts)
    return np.abs(tangential) > mu * normal + 1e-12


def _largest(g, thetas: np.ndarray) -> tuple[float, float]:
    """The largest of g over the circle: a sweep, then a bounded search around its best."""
    values = np.array([g(t) for t in thetas])
    k = int(np.argmax(values))
    step = thetas[1] - thetas[0]
    found = minimize_scalar(lambda t: -g(t), bounds=(thetas[k] - step, thetas[k] + step),
                            method="bounded", options={"xatol": 1e-12})
    if -found.fun > values[k]:
        return float(-found.fun), float(found.x)
    return float(values[k]), float(thetas[k])


def _thetas() -> np.ndarray:
    return np.linspace(0.0, 2 * math.pi, SWEEP, endpoint=False)


@lru_cache(maxsize=8)
def critical(rule: str = "mean", mu: float = MU) -> tuple[float, float]:
    """The least internal force that holds the body against every θ, and the θ needing it
    (cached).

    >>> [round(x, 6) for x in critical()], round(math.atan(2), 6)   # tan θ = 2
    ([1.118034, 1.107149], 1.107149)
    """
    return _largest(lambda t: least_squeeze_at(t, rule, mu), _thetas())


def largest_x_force(rule: str = "mean", fint: float | None = None, *,
                    at_critical_angle: bool = False) -> float:
    """The largest |x component| of a finger force over every θ, with internal force
    ``fint`` (the rule's critical one by default); ``at_critical_angle`` reads it at the
    critical θ only (a mistake).

    >>> round(largest_x_force(), 6), round((1 + math.sqrt(5)) / 2, 6)
    (1.618034, 1.618034)
    >>> round(largest_x_force("min"), 6)
    2.0
    """
    squeeze, worst = critical(rule)
    fint = squeeze if fint is None else fint

    def biggest(theta: float) -> float:
        return float(np.abs(finger_forces(theta, fint, rule)[0::2]).max())

    if at_critical_angle:
        return biggest(worst)
    return _largest(biggest, _thetas())[0]
