"""Week 4's answers: grasp metrics.

- Q1.1  the linear mapping: the least internal force that holds the block against an
        external force of 1 in every direction, and the largest x component of a finger
        force it then takes (:mod:`reference.metrics.grasp_matrix`)
- Q1.2  the same two numbers under Yoshikawa and Nagai's min rule
- Q2.1  the least μ for which the three fingers at the midpoints of the trapezoid's bottom and
        slanted sides hold it against any wrench (:mod:`reference.metrics.hulls`)
- Q2.2  four fingers, μ = 0.5, placed on the sides to make the least wrench as large as it
        gets: :func:`best_placement` finds one by a search, :func:`placement_holds` and
        :func:`quality_matches` judge a student's placement and the least wrench it claims

Q1.3, Q2.1's meaning and Q2.3 are written answers.  Each function's keyword switches are the
known mistakes, documented where they act: ``outward_normal``, ``at_critical_angle``,
``min_rule``, ``linear_rule`` and ``half_angle_is_mu``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import sympy as sp

from reference.metrics import grasp_matrix, hulls, trapezoid
from reference.metrics.trapezoid import BOTTOM, LEFT, RIGHT, TOP, midpoint, side_of

Q2_MU = 0.5
"""The friction of Q2.2's fingers."""
Q2_FINGERS = 4
WITHIN = 0.10
"""Q2.2 accepts a placement whose least wrench is within this fraction of the search's best."""
QUALITY_TOLERANCE = 1e-3
"""Q2.2: the least wrench a student states must be their placement's, to this fraction (the
same hull, computed twice, differs only by rounding)."""


def _number(value: float) -> sp.Float:
    return sp.Float(value, 15)


# Q1.1 and Q1.2 --------------------------------------------------------------------------

def _internal(rule: str, outward_normal: bool) -> sp.Float:
    """The critical internal force; measured along the outward normals it changes sign."""
    force, _ = grasp_matrix.critical(rule)
    return _number(-force if outward_normal else force)


def linear_internal_force(*, outward_normal: bool = False, min_rule: bool = False
                          ) -> sp.Float:
    """Q1.1: the least mean inward force that keeps both fingers from slipping under an
    external force of 1 in any direction (√5/2: the worst direction has tan θ = 2).

    >>> print(f"{linear_internal_force():.6f} {math.sqrt(5) / 2:.6f}")
    1.118034 1.118034
    """
    return _internal("min" if min_rule else "mean", outward_normal)


def linear_largest_x(*, at_critical_angle: bool = False, min_rule: bool = False) -> sp.Float:
    """Q1.1: the largest x component of a finger force, over every direction, with that
    internal force ((1 + √5)/2, when the load pushes along x).  ``at_critical_angle`` reads
    it only in the direction that needs the most internal force.

    >>> print(f"{linear_largest_x():.6f} {linear_largest_x(at_critical_angle=True):.6f}")
    1.618034 1.341641
    """
    rule = "min" if min_rule else "mean"
    return _number(grasp_matrix.largest_x_force(rule, at_critical_angle=at_critical_angle))


def min_internal_force(*, outward_normal: bool = False, linear_rule: bool = False
                       ) -> sp.Float:
    """Q1.2: the least internal force under the min rule, where it is the smaller inward
    component: 1, what the load's tangential half alone needs at μ = 0.5.

    >>> print(f"{min_internal_force():.6f} {min_internal_force(linear_rule=True):.6f}")
    1.000000 1.118034
    """
    return _internal("mean" if linear_rule else "min", outward_normal)


def min_largest_x(*, at_critical_angle: bool = False, linear_rule: bool = False) -> sp.Float:
    """Q1.2: the largest x component of a finger force under the min rule: 2, when the load
    pushes along x and the far finger takes all of it on top of the squeeze.

    >>> print(f"{min_largest_x():.6f}")
    2.000000
    """
    rule = "mean" if linear_rule else "min"
    return _number(grasp_matrix.largest_x_force(rule, at_critical_angle=at_critical_angle))


# Q2.1 -----------------------------------------------------------------------------------

THREE = (midpoint(BOTTOM), midpoint(RIGHT), midpoint(LEFT))
"""Q2.1's fingers: the midpoints of the bottom and of the two slanted sides."""
HANDOUT_FOUR = (*THREE, midpoint(TOP))
"""The four fingers the course's script starts Q2.2 from (Q2.1's and one on top): their
least wrench is the script's own work, no answer."""


def least_mu(*, half_angle_is_mu: bool = False, fingers: tuple = THREE) -> sp.Float:
    """Q2.1: the least μ for which the fingers' union hull surrounds the origin, found by
    bisection on the least wrench.  All three fingers push upwards; only cones wider than
    45° reach a downward force, so μ = tan 45° = 1 (π/4 under ``half_angle_is_mu``).

    >>> print(f"{least_mu():.6f} {least_mu(half_angle_is_mu=True):.6f} {math.pi / 4:.6f}")
    1.000000 0.785398 0.785398
    """
    def holds(mu: float) -> bool:
        return hulls.union_quality(fingers, mu, half_angle_is_mu=half_angle_is_mu) > 1e-12

    low, high = 0.0, 1.0
    while not holds(high):
        low, high = high, 2 * high
    while high - low > 1e-12:
        middle = (low + high) / 2
        low, high = (low, middle) if holds(middle) else (middle, high)
    return _number(high)


# Q2.2 -----------------------------------------------------------------------------------

def best_placement() -> sp.Matrix:
    """Q2.2: a placement of four fingers with the largest least wrench the search finds, as
    the course's ``frames`` (one row per finger: x, y, the outward normal's angle).

    >>> frames = best_placement()
    >>> frames.shape, round(hulls.union_quality(_frames(frames), Q2_MU), 4)
    ((4, 3), 0.7555)
    """
    _, frames = trapezoid.search(Q2_FINGERS, Q2_MU)
    return sp.Matrix([[_number(c) for c in frame] for frame in frames])


def best_quality() -> sp.Float:
    """Q2.2: the least wrench of :func:`best_placement`.

    >>> print(f"{best_quality():.4f}")
    0.7555
    """
    return _number(hulls.union_quality(_frames(best_placement()), Q2_MU))


def _frames(value: Any) -> list[tuple[float, float, float]]:
    return [tuple(float(value[i, j]) for j in range(3)) for i in range(value.rows)]


def _read_placement(value: Any) -> list[tuple[float, float, float]] | str:
    """The student's frames as floats, or why they cannot be read (a sentence)."""
    if not isinstance(value, sp.MatrixBase) or value.cols != 3:
        return "the placement should be a matrix of frames, one row (x, y, angle) per finger"
    if value.rows != Q2_FINGERS:
        return f"the placement should have {Q2_FINGERS} fingers, not {value.rows}"
    frames = _frames(value)
    if not all(math.isfinite(c) for frame in frames for c in frame):
        return "every x, y and angle of the placement should be a finite number"
    for k, frame in enumerate(frames, 1):
        side = side_of(frame, tolerance=1e-3)
        if side is None:
            return f"finger {k} at ({frame[0]:.3g}, {frame[1]:.3g}) is not on a side of the body"
        turn = math.remainder(frame[2] - side.normal_angle, 2 * math.pi)
        if abs(abs(turn) - math.pi) <= 1e-3:
            return (f"finger {k}'s angle points into the body: a frame's angle is that of "
                    "the side's outward normal")
        if abs(turn) > 1e-3:
            degrees = abs(math.remainder(math.radians(frame[2]) - side.normal_angle,
                                         2 * math.pi)) <= 1e-3
            return (f"finger {k}'s angle, {frame[2]:.3g} rad, is not the normal of the side "
                    "it is on" + (": it is that normal in degrees, and a frame's angle is "
                                  "in radians" if degrees else ""))
    return frames


def placement_holds(value: Any, *, answer: Any) -> tuple[bool, str]:
    """Q2.2's checker of the placement: four fingers on the body's sides, with the sides'
    outward normals, whose union hull's least wrench (μ = 0.5) is within 10% of that of
    ``answer``, the search's best.  Its sentences hold no least wrench, the student's or
    the best: the one is the next part's answer, and the other would follow from it.

    >>> placement_holds(best_placement(), answer=best_placement())
    (True, "the placement's least wrench is within 10% of the best placement's")
    >>> placement_holds(sp.Matrix([THREE[0], THREE[1], THREE[2], THREE[0]]),
    ...                 answer=best_placement())
    (False, 'the placement does not hold the body against every wrench')
    >>> in_degrees = best_placement().copy()
    >>> in_degrees[:, 2] = in_degrees[:, 2].applyfunc(lambda a: math.degrees(float(a)))
    >>> placement_holds(in_degrees, answer=best_placement())[1]  # doctest: +ELLIPSIS
    "finger 1's angle, -45 rad, ... it is that normal in degrees, and a frame's angle is in radians"
    """
    frames = _read_placement(value)
    if isinstance(frames, str):
        return False, frames
    quality = hulls.union_quality(frames, Q2_MU)
    best = hulls.union_quality(_frames(answer), Q2_MU)
    if quality <= 0:
        return False, "the placement does not hold the body against every wrench"
    if quality < (1 - WITHIN) * best:
        return False, ("the placement's least wrench is more than 10% below the best "
                       "placement's: the search can do better")
    return True, "the placement's least wrench is within 10% of the best placement's"


def quality_matches(value: Any, *, parts: Mapping[str, Any]) -> tuple[bool | None, str]:
    """Q2.2's checker of the least wrench the student states: it must be the least wrench
    of their own placement (part ``frames``), to rounding.

    >>> quality_matches(sp.Matrix([[best_quality()]]), parts={"frames": best_placement()})
    (True, "it is your placement's least wrench")
    >>> quality_matches(sp.Matrix([[1]]), parts={})
    (None, 'no placement was found to compute its least wrench')
    """
    if "frames" not in parts:
        return None, "no placement was found to compute its least wrench"
    frames = _read_placement(parts["frames"])
    if isinstance(frames, str):
        return False, "its placement cannot be judged, so neither can its least wrench"
    stated = float(value[0])
    quality = hulls.union_quality(frames, Q2_MU)
    if math.isclose(stated, quality, rel_tol=QUALITY_TOLERANCE, abs_tol=1e-9):
        if all(math.isclose(a, b, abs_tol=1e-9) for frame, start in zip(frames, HANDOUT_FOUR)
               for a, b in zip(frame, start)):
            return False, ("it is the least wrench of the placement the course's script "
                           "starts from, which it computes itself: place the four fingers "
                           "yourself")
        return True, "it is your placement's least wrench"
    cone = hulls.union_quality(frames, Q2_MU, half_angle_is_mu=True)
    if math.isclose(stated, cone, rel_tol=QUALITY_TOLERANCE):
        return False, ("it is your placement's least wrench with cones of half-angle μ; "
                       "the half-angle is atan μ")
    return False, "it is not your placement's least wrench"
