"""Week 4's reference (grasp metrics): the closed forms the numerical answers must meet, the
mistake switches, the hulls against hand-checked cases, and the Q2.2 checkers."""

import itertools
import math
import re

import numpy as np
import pytest
import sympy as sp

from reference.metrics import grasp_matrix as gm
from reference.metrics import hulls, trapezoid
from reference.metrics import questions as q


# Q1: the two-finger grasp ---------------------------------------------------------------

def test_the_grasp_matrix_maps_finger_forces_to_the_body_wrench_and_the_squeeze():
    forces = np.array([1.0, 0.5, -2.0, 0.25])    # fx1, fy1, fx2, fy2
    fxb, fyb, mzb, fint = gm.grasp_matrix() @ forces
    assert (fxb, fyb) == (-1.0, 0.75)
    assert mzb == pytest.approx(-1 * 0.5 + 1 * 0.25)           # p × f about the centre
    assert fint == pytest.approx((1.0 + 2.0) / 2)              # the mean inward component
    for inverse in gm.mappings("min"):
        assert np.allclose(np.linalg.inv(inverse) @ inverse, np.eye(4))


def test_the_least_squeeze_holds_exactly_there_and_slips_just_below():
    for rule in gm.RULES:
        for theta in np.linspace(0, 2 * math.pi, 37):
            least = gm.least_squeeze_at(theta, rule)
            assert not gm.slips(gm.finger_forces(theta, least + 1e-9, rule)).any()
            if least > 1e-6:
                assert gm.slips(gm.finger_forces(theta, least * (1 - 1e-6), rule)).any()


def test_the_answers_meet_their_closed_forms():
    # linear: the worst direction has tan θ = 2, fint = √5/2, and then |fx| reaches (1+√5)/2;
    # min rule: the tangential half of the load alone, 1/(2μ), and |fx| = 1 + 1
    assert float(q.linear_internal_force()) == pytest.approx(math.sqrt(5) / 2, rel=1e-9)
    assert float(q.linear_largest_x()) == pytest.approx((1 + math.sqrt(5)) / 2, rel=1e-9)
    assert float(q.min_internal_force()) == pytest.approx(1 / (2 * gm.MU), rel=1e-9)
    assert float(q.min_largest_x()) == pytest.approx(2.0, rel=1e-9)
    assert gm.critical("mean")[1] % math.pi == pytest.approx(math.atan(2), rel=1e-6)


def test_each_switch_is_the_mistake_it_names():
    assert float(q.linear_internal_force(outward_normal=True)) == \
        pytest.approx(-math.sqrt(5) / 2)
    theta = gm.critical("mean")[1]
    at_worst = np.abs(gm.finger_forces(theta, math.sqrt(5) / 2)[0::2]).max()
    assert float(q.linear_largest_x(at_critical_angle=True)) == pytest.approx(at_worst)
    assert float(q.linear_internal_force(min_rule=True)) == float(q.min_internal_force())
    assert float(q.min_internal_force(linear_rule=True)) == float(q.linear_internal_force())
    assert float(q.least_mu(half_angle_is_mu=True)) == pytest.approx(math.pi / 4, rel=1e-9)


# Q2: cones, hulls, the least wrench -----------------------------------------------------

def test_cone_edges_are_unit_forces_at_atan_mu_about_the_inward_normal():
    frame = trapezoid.midpoint(trapezoid.BOTTOM)
    for mu in (0.3, 0.5, 1.0):
        edges = hulls.cone_edges(frame, mu)
        assert np.allclose(np.linalg.norm(edges, axis=1), 1)
        assert np.allclose(edges @ [0, 1], math.cos(math.atan(mu)))   # about +y, inwards
    assert np.allclose(hulls.cone_edges(frame, 0.5, outward_normal=True),
                       -hulls.cone_edges(frame, 0.5))


def test_the_least_wrench_of_a_cube_of_wrenches_is_its_half_width():
    cube = np.array(list(itertools.product((-2.0, 2.0), repeat=3)))
    assert hulls.least_wrench(cube) == pytest.approx(2.0)
    assert hulls.least_wrench(cube + [3, 0, 0]) == 0.0          # the origin outside
    flat = np.column_stack([cube[:, :2], np.zeros(len(cube))])
    assert hulls.least_wrench(flat) == 0.0          # no torque at all: no hull, no hold


def test_the_three_midpoint_fingers_hold_only_above_mu_one():
    assert hulls.union_quality(q.THREE, 0.99) == 0.0
    assert hulls.union_quality(q.THREE, 1.01) > 0.0
    assert float(q.least_mu()) == pytest.approx(1.0, abs=1e-9)


def test_the_minkowski_hull_holds_the_union_hull():
    frames = q._frames(q.best_placement())
    assert hulls.minkowski_quality(frames, 0.5) >= hulls.union_quality(frames, 0.5)


def test_the_sides_and_their_outward_normals():
    assert [round(math.degrees(s.normal_angle)) for s in trapezoid.SIDES] == [-45, 90, -135, -90]
    assert sum(s.length for s in trapezoid.SIDES) == pytest.approx(8 + 4 * math.sqrt(2))
    for frame in trapezoid.candidates(0.5):
        assert trapezoid.side_of(frame) is not None


def test_the_search_beats_every_placement_a_coarser_search_tries():
    best = float(q.best_quality())
    coarse = trapezoid.candidates(1.5)
    for combination in itertools.combinations(coarse, 4):
        assert hulls.union_quality(combination, 0.5) <= best + 1e-12


# Q2.2's checkers --------------------------------------------------------------------------

STARTER = sp.Matrix([[0, -1, -math.pi / 2], [2, 0, -math.pi / 4], [-2, 0, -3 * math.pi / 4],
                     [0, 1, math.pi / 2]])


def test_the_best_placement_and_one_within_ten_percent_are_accepted():
    best = q.best_placement()
    assert q.placement_holds(best, answer=best)[0]
    near = best.copy()
    near[1, 0] += 0.05                                           # slid along the top
    quality = hulls.union_quality(q._frames(near), 0.5)
    assert quality >= 0.9 * float(q.best_quality())
    assert q.placement_holds(near, answer=best) == (
        True, "the placement's least wrench is within 10% of the best placement's")


@pytest.mark.parametrize("frames, reason", [
    (STARTER, "more than 10% below the best placement's"),
    (sp.Matrix([[0, 0, 0]] * 4), "finger 1 at (0, 0) is not on a side of the body"),
    (sp.Matrix([[0, -1, math.pi / 2], *STARTER.tolist()[1:]]),
     "finger 1's angle points into the body"),
    (sp.Matrix([[0, -1, 0], *STARTER.tolist()[1:]]), "is not the normal of the side"),
    (STARTER[:3, :], "should have 4 fingers, not 3"),
    (sp.Matrix([[0, -1]] * 4), "one row (x, y, angle) per finger"),
    (sp.Matrix([[sp.nan, -1, 0], *STARTER.tolist()[1:]]), "finite number"),
])
def test_a_placement_is_refused_with_its_reason(frames, reason):
    accepted, said = q.placement_holds(frames, answer=q.best_placement())
    assert not accepted and reason in said


def test_no_sentence_of_the_checkers_holds_a_least_wrench():
    """The student sees them: the placement's least wrench is the next part's answer, and
    the best one's would tell how far to search."""
    best = q.best_placement()
    for frames in (best, STARTER, STARTER[:3, :]):
        for _, said in (q.placement_holds(frames, answer=best),
                        q.quality_matches(sp.Matrix([[0.5]]), parts={"frames": frames})):
            assert not re.search(r"\d\.\d|\d+%", said.replace("10%", "")), said


def test_the_stated_least_wrench_must_be_the_placements_own():
    best = q.best_placement()
    moved = STARTER.copy()
    moved[3, 0] = 0.5  # the top finger, moved along its side
    mine = hulls.union_quality(q._frames(moved), 0.5)
    assert q.quality_matches(sp.Matrix([[mine]]), parts={"frames": moved})[0] is True
    # the course's script computes its own starting placement's: no answer of the student's
    own = hulls.union_quality(q._frames(STARTER), 0.5)
    assert q.quality_matches(sp.Matrix([[own]]), parts={"frames": STARTER}) == (
        False, "it is the least wrench of the placement the course's script starts from, "
               "which it computes itself: place the four fingers yourself")
    assert q.quality_matches(sp.Matrix([[q.best_quality()]]), parts={"frames": STARTER}) == (
        False, "it is not your placement's least wrench")
    assert q.quality_matches(sp.Matrix([[own * 1.002]]), parts={"frames": STARTER})[0] is False
    mistaken = hulls.union_quality(q._frames(best), 0.5, half_angle_is_mu=True)
    said = q.quality_matches(sp.Matrix([[mistaken]]), parts={"frames": best})
    assert said[0] is False and "half-angle" in said[1]
    assert q.quality_matches(sp.Matrix([[0.7]]), parts={})[0] is None
