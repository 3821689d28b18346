"""Kim's counting rule, Cutkosky & Kao's Table III, and where geometry overrules counting."""

import pytest
import sympy as sp

from reference.grasp import finger_count as fc

# Kim, Table 1 (soft fingers, no coupling): (c) for 2-5 fingers, Ko 2x2 .. 6x6, as published.
KIM_TABLE_1_C = [
    [5, 2, -2, -7, -13],
    [9, 6, 2, -3, -9],
    [13, 10, 6, 1, -5],
    [17, 14, 10, 5, -1],
]


def test_soft_counting_table_equals_kims_table_1():
    rows = fc.counting_table("soft", "none")
    assert [[r.c for r in rows if r.fingers == k] for k in range(2, 6)] == KIM_TABLE_1_C
    assert all(r.feasible == (r.c >= 0) for r in rows)
    assert {r.fingers: r.a for r in rows} == {2: 8, 3: 12, 4: 16, 5: 20}
    assert fc.c_table() == sp.Matrix(KIM_TABLE_1_C)


@pytest.mark.parametrize("contact, expected", [
    ("frictionless", (21, 21, 6)),
    ("hard", (7, 4, 2)),
    ("soft", (6, 3, 2)),
])
def test_minimum_fingers_for_full_stiffness_equal_table_iii(contact, expected):
    assert tuple(fc.fingers_for_full_stiffness(contact, c) for c in fc.COUPLINGS) == expected


def test_task_catalog_needs_kims_finger_counts():
    assert {t: fc.minimum_fingers(n) for t, n in fc.TASKS.items()} == {
        "peg-in-hole": 4, "writing": 2, "mouse": 2, "full 6x6": 6}


def test_unknown_coupling_is_refused():
    with pytest.raises(ValueError, match="unknown coupling"):
        fc.controllable_entries(2, "soft", "loose")


def test_b_maps_diagonal_fingertip_stiffness_to_ko():
    G = fc.planar_two_finger_grip(2)
    k = sp.Matrix([3, 5, 7, 11])
    Ko = G.T * sp.diag(*k) * G
    assert fc.stiffness_map(G) * k == fc.upper_entries(Ko)


def test_planar_pinch_cannot_couple_x_and_y_although_counting_allows_it():
    # Both contacts sense x alone and y alone, so no column of B reaches the xy entry:
    # B's rows are (1,0,1,0), (0,0,0,0), (0,1,0,1) -> rank 2 < 3.
    G = fc.planar_two_finger_grip()[:, :2]
    assert fc.count_row(2, 2, "planar").feasible
    assert fc.stiffness_map(G).rank() == 2
    assert fc.stiffness_map(fc.planar_two_finger_grip()).rank() == 3


def test_example2_soft_grasp_reaches_only_half_a_planar_ko():
    check = fc.geometry_checks()[0]
    assert (check.n, check.b, check.counting, check.rank) == (3, 6, True, 3)
    assert not check.possible


def test_solving_eq16_exactly_when_b_allows_it():
    G = fc.planar_two_finger_grip(2)[:, :2]
    solution = fc.solve_fingertip_stiffness(G, sp.diag(4, 6))
    assert solution.exact and solution.residual == 0
    assert fc.stiffness_map(G) * solution.stiffness == fc.upper_entries(sp.diag(4, 6))
    assert all(k >= 0 for k in solution.stiffness)


def test_unreachable_ko_gets_the_nonnegative_least_squares_fit_and_its_residual():
    G = fc.planar_two_finger_grip(2)[:, :2]
    solution = fc.solve_fingertip_stiffness(G, sp.Matrix([[2, 1], [1, 3]]))
    assert not solution.exact
    assert solution.residual == 1  # the xy coupling of 1 is out of reach
    assert all(k >= 0 for k in solution.stiffness)


def test_negative_stiffness_is_never_offered():
    solution = fc.solve_fingertip_stiffness(sp.eye(2), sp.diag(-3, 5))
    assert list(solution.stiffness) == [0, 5] and solution.residual == 9


def test_symbols_must_be_numbers_before_solving():
    with pytest.raises(ValueError, match="substitute numbers"):
        fc.solve_fingertip_stiffness(fc.planar_two_finger_grip(), sp.eye(3))
