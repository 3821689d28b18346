"""Q2's grasp quality: friction cones, the wrenches they span, and the least wrench.

A finger on the side of a planar body at (x, y), the side's outward normal at angle α, pushes
inwards, along α + π.  With friction μ it can push anywhere in the cone of half-angle
φ = atan μ about that direction; the cone's two edges, as unit forces f, give the primitive
wrenches w = (fx, fy, mz), mz = x fy − y fx, the moment about the body's origin.

Two hulls of the primitive wrenches measure a grasp (Ferrari and Canny):

- the **union hull**, the convex hull of every finger's edges: the wrenches the grasp can
  resist when the fingers' forces together are at most 1;
- the **Minkowski-sum hull**, the hull of every sum of one wrench of each finger, a wrench
  being one of its edges or none: the wrenches it can resist when each finger's force is at
  most 1 (each finger's set is its cone cut at the unit edges, the hull of 0 and the edges).

The grasp holds the body against any wrench (force closure) when the origin lies inside the
hull; its **least wrench** is then the distance from the origin to the nearest facet, the size
of the smallest disturbance, in its worst direction, that the grasp can just resist.  A hull
that does not surround the origin has least wrench 0.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from scipy.spatial import ConvexHull, QhullError

Frame = tuple[float, float, float]
"""A finger: x, y and the angle of the side's outward normal, as the course's ``frames``."""


def cone_edges(frame: Frame, mu: float, *, half_angle_is_mu: bool = False,
               outward_normal: bool = False) -> np.ndarray:
    """The two unit forces on the edges of a finger's friction cone (2x2, one per row).

    ``half_angle_is_mu`` takes μ itself for the half-angle, not atan μ; ``outward_normal``
    points the cone along the outward normal: both are mistakes.

    >>> cone_edges((0.0, -1.0, -math.pi / 2), 1.0).round(6) + 0.0
    array([[ 0.707107,  0.707107],
           [-0.707107,  0.707107]])
    """
    half = mu if half_angle_is_mu else math.atan(mu)
    push = frame[2] + (0.0 if outward_normal else math.pi)
    return np.array([[math.cos(push + s * half), math.sin(push + s * half)] for s in (-1, 1)])


def wrench(frame: Frame, force: Sequence[float]) -> np.ndarray:
    """(fx, fy, mz) of ``force`` applied at the frame's point, mz about the origin.

    >>> wrench((2.0, 0.0, 0.0), (0.0, 1.0)).tolist()
    [0.0, 1.0, 2.0]
    """
    x, y = frame[0], frame[1]
    fx, fy = force
    return np.array([fx, fy, x * fy - y * fx], dtype=float)


def primitive_wrenches(frames: Sequence[Frame], mu: float, **mistakes: bool) -> np.ndarray:
    """Every finger's two edge wrenches, finger by finger ((2n)x3).

    >>> primitive_wrenches([(2.0, 0.0, -math.pi / 4)], 1.0).round(6) + 0.0
    array([[ 0.,  1.,  2.],
           [-1.,  0.,  0.]])
    """
    return np.array([wrench(frame, edge) for frame in frames
                     for edge in cone_edges(frame, mu, **mistakes)])


def minkowski_wrenches(frames: Sequence[Frame], mu: float, **mistakes: bool) -> np.ndarray:
    """Every sum of one wrench of each finger, an edge or none (3ⁿ x 3).

    >>> minkowski_wrenches([(0.0, -1.0, -math.pi / 2)] * 2, 1.0).shape
    (9, 3)
    """
    edges = primitive_wrenches(frames, mu, **mistakes).reshape(len(frames), 2, 3)
    per_finger = [np.vstack([np.zeros(3), finger]) for finger in edges]
    return np.array([sum(choice) for choice in itertools.product(*per_finger)])


def least_wrench(wrenches: np.ndarray) -> float:
    """The distance from the origin to the nearest facet of the wrenches' hull, or 0 if the
    hull does not surround the origin (or is flat, as a grasp without torque is).

    >>> cube = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))
    >>> least_wrench(cube), least_wrench(cube + 2)
    (1.0, 0.0)
    """
    try:
        hull = ConvexHull(wrenches)
    except (QhullError, ValueError):
        return 0.0
    distances = -hull.equations[:, 3]   # unit outward normals: n·w + d <= 0 inside
    return max(0.0, float(distances.min()))


def union_quality(frames: Sequence[Frame], mu: float, **mistakes: bool) -> float:
    """The least wrench of the union hull of the fingers' cones."""
    return least_wrench(primitive_wrenches(frames, mu, **mistakes))


def minkowski_quality(frames: Sequence[Frame], mu: float, **mistakes: bool) -> float:
    """The least wrench of the Minkowski-sum hull of the fingers' cones."""
    return least_wrench(minkowski_wrenches(frames, mu, **mistakes))
