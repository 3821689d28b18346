"""Q2's body, the course's trapezoid, and where fingers can go on it.

The trapezoid has the vertices (1, −1), (3, 1), (−3, 1), (−1, −1), anticlockwise: a bottom of
length 2, two slanted sides of length 2√2 and a top of length 6.  A finger on a side is the
course's frame (x, y, α), α the side's outward normal's angle.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from reference.metrics.hulls import Frame, primitive_wrenches, least_wrench

VERTICES = ((1.0, -1.0), (3.0, 1.0), (-3.0, 1.0), (-1.0, -1.0))


@dataclass(frozen=True)
class Side:
    """The side from ``start`` to ``end``, with its outward normal's angle."""

    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def normal_angle(self) -> float:
        """The outward normal of an anticlockwise polygon's side: its direction turned −90°."""
        (x0, y0), (x1, y1) = self.start, self.end
        return math.atan2(-(x1 - x0), y1 - y0)

    def at(self, s: float) -> Frame:
        """The frame of a finger at arc length ``s`` from the start."""
        (x0, y0), (x1, y1) = self.start, self.end
        t = s / self.length
        return (x0 + t * (x1 - x0), y0 + t * (y1 - y0), self.normal_angle)

    def distance(self, x: float, y: float) -> float:
        """How far (x, y) lies from this side (the segment)."""
        (x0, y0), (x1, y1) = self.start, self.end
        dx, dy = x1 - x0, y1 - y0
        t = min(1.0, max(0.0, ((x - x0) * dx + (y - y0) * dy) / (dx * dx + dy * dy)))
        return math.hypot(x - (x0 + t * dx), y - (y0 + t * dy))


SIDES = tuple(Side(VERTICES[i], VERTICES[(i + 1) % 4]) for i in range(4))
"""The right slanted side, the top, the left slanted side, the bottom.

>>> [round(math.degrees(side.normal_angle)) for side in SIDES]
[-45, 90, -135, -90]
"""
RIGHT, TOP, LEFT, BOTTOM = SIDES


def midpoint(side: Side) -> Frame:
    """The frame of a finger at the middle of a side.

    >>> midpoint(RIGHT)[:2], midpoint(BOTTOM)[:2]
    ((2.0, 0.0), (0.0, -1.0))
    """
    return side.at(side.length / 2)


def candidates(spacing: float) -> list[Frame]:
    """Finger frames along every side, about ``spacing`` apart, none on a vertex (where the
    normal is not defined): the centres of equal cells of each side."""
    frames = []
    for side in SIDES:
        cells = max(1, round(side.length / spacing))
        frames += [side.at((k + 0.5) * side.length / cells) for k in range(cells)]
    return frames


@lru_cache(maxsize=8)
def search(fingers: int, mu: float, spacing: float = 0.5, **mistakes: bool
           ) -> tuple[float, tuple[Frame, ...]]:
    """The best placement of ``fingers`` fingers among the :func:`candidates`, by the union
    hull's least wrench, then improved finger by finger: each slides along its side by a step
    that halves while no slide helps.  Returns (least wrench, frames); cached.

    >>> quality, frames = search(3, 1.5, spacing=1.0)
    >>> round(quality, 3), len(frames)
    (0.523, 3)
    """
    points = candidates(spacing)
    edges = np.array([primitive_wrenches([f], mu, **mistakes) for f in points])
    best, chosen = -1.0, ()
    for combination in itertools.combinations(range(len(points)), fingers):
        quality = least_wrench(edges[list(combination)].reshape(-1, 3))
        if quality > best:
            best, chosen = quality, combination
    return refine([points[i] for i in chosen], mu, spacing / 2, **mistakes)


def _slide(frame: Frame, by: float) -> Frame | None:
    """The frame moved ``by`` along its side, or None if that leaves the side."""
    side = side_of(frame)
    s = math.dist(side.start, frame[:2]) + by
    return side.at(s) if 0 < s < side.length else None


def refine(frames: Sequence[Frame], mu: float, step: float, smallest: float = 1e-4,
           **mistakes: bool) -> tuple[float, tuple[Frame, ...]]:
    """Slide fingers along their sides while that raises the least wrench."""
    frames = list(frames)
    best = least_wrench(primitive_wrenches(frames, mu, **mistakes))
    while step >= smallest:
        moved = False
        for i, by in itertools.product(range(len(frames)), (step, -step)):
            slid = _slide(frames[i], by)
            if slid is None:
                continue
            trial = frames[:i] + [slid] + frames[i + 1:]
            quality = least_wrench(primitive_wrenches(trial, mu, **mistakes))
            if quality > best + 1e-12:
                best, frames, moved = quality, trial, True
        if not moved:
            step /= 2
    return best, tuple(frames)


def side_of(frame: Frame, tolerance: float = 1e-6) -> Side | None:
    """The side a frame's point lies on, or None; at a vertex, the side its normal fits."""
    near = [s for s in SIDES if s.distance(frame[0], frame[1]) <= tolerance]
    for side in near:
        if abs(math.remainder(frame[2] - side.normal_angle, 2 * math.pi)) <= 1e-6:
            return side
    return near[0] if near else None
