"""The reference library reproduces the paper's published answers and the known mistakes."""

import inspect
import random

import pytest
import sympy as sp

from reference.grasp import example2 as ex
from reference.grasp.contacts import contact_H, hard_contact_H, soft_contact_H
from reference.grasp.fingers import PAPER_TYPO_ENTRIES, left_finger
from reference.grasp.stiffness import SingularContactError

w, L, ka, kb, kc, kq, fn, r = ex.w, ex.link, ex.ka, ex.kb, ex.kc, ex.kq, ex.fn, ex.r

# Published forms, typed from the paper (eqs 29, 30) and the assignment's derived answers.
EQ29 = (2 / L**2) * sp.Matrix([
    [kb + kc, 0, 0, 0, 0, -w * kc],
    [0, kc, 0, 0, 0, 0],
    [0, 0, ka, 0, 0, 0],
    [0, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, w**2 * ka, 0],
    [-w * kc, 0, 0, 0, 0, w**2 * kc],
])
SOFT = sp.Matrix([
    [4 * ka / L**2, 0, 0, 0, 0, -2 * ka * w / L**2],
    [0, 2 * ka / L**2, 0, 0, 0, 0],
    [0, 0, 2 * (ka + kq) / L**2, -2 * kq / L, 0, 0],
    [0, 0, -2 * kq / L, 2 * kq, 0, 0],
    [0, 0, 0, 0, 2 * w**2 * (ka + kq) / L**2, 0],
    [-2 * ka * w / L**2, 0, 0, 0, 0, 2 * ka * w**2 / L**2],
])
EQ30 = sp.diag(0, -2 * fn / L, 0, 0, -2 * fn * w, -2 * fn * w * (L + w) / L)
ROLLING = sp.diag(0, -2 * fn / L, 0, 0, 2 * fn * (r - w), 2 * fn * (r - w) * (L + w) / L)


def same(a: sp.Matrix, b: sp.Matrix) -> bool:
    return a.shape == b.shape and all(sp.cancel(x - y) == 0 for x, y in zip(a, b))


def test_q1_equals_eq29_in_general_and_paper_form():
    Kb = ex.q1_direct_stiffness().answer
    assert same(Kb, EQ29)
    assert same(ex.paper_form(Kb), sp.Matrix([
        [2 * kb + 2 * kc, 0, 0, 0, 0, -2 * w * kc], [0, 2 * kc, 0, 0, 0, 0],
        [0, 0, 2 * ka, 0, 0, 0], [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 2 * w**2 * ka, 0],
        [-2 * w * kc, 0, 0, 0, 0, 2 * w**2 * kc]]))


def test_q2_soft_finger_stiffness_equals_the_derived_matrix():
    assert same(ex.q2_soft_finger_stiffness().answer, SOFT)


def test_q3_equals_eq30_and_q4_the_rolling_form():
    assert same(ex.q3_geometric_stiffness().answer, EQ30)
    assert same(ex.paper_form(ex.q3_geometric_stiffness().answer), EQ30.subs(L, 1))
    assert same(ex.q4_rolling_stiffness().answer, ROLLING)


def test_critical_radius_is_derived_as_the_half_width():
    assert ex.q4r_critical_radius() == w
    # and it moves with the physics: the wrong rolling sign gives another root
    assert ex.q4r_critical_radius(rolling_sign=True) == -w


def test_effective_stiffness_is_the_sum_eq31():
    assert same(ex.effective_stiffness(), EQ29 + EQ30)


@pytest.mark.parametrize("seed", range(5))
def test_kb_is_symmetric_psd_and_stiffless_only_in_x_rotation(seed):
    Kb = ex.q1_direct_stiffness().answer
    rng = random.Random(seed)
    point = {s: sp.Rational(rng.randint(1, 60), rng.randint(1, 7)) for s in Kb.free_symbols}
    K = Kb.subs(point)
    assert K == K.T
    assert all(ev >= 0 for ev in K.eigenvals())
    null = K.nullspace()
    assert len(null) == 1 and null[0].normalized() == sp.Matrix([0, 0, 0, 1, 0, 0])


def test_geometric_stiffness_is_symmetric_here():
    for K in (ex.q3_geometric_stiffness().answer, ex.q4_rolling_stiffness().answer):
        assert K == K.T


def test_intermediates_are_kept_per_finger():
    q1 = ex.q1_direct_stiffness()
    assert [t.finger for t in q1.fingers] == ["left", "right"]
    assert same(q1.fingers[0].Kb + q1.fingers[1].Kb, q1.answer)
    assert q1.fingers[0].Cf.shape == (6, 6) and q1.fingers[0].Kp.shape == (6, 6)
    q3 = ex.q3_geometric_stiffness()
    assert q3.fingers[0].relative_twist.shape == (6, 1)
    assert q3.fingers[0].delta_J.shape == (6, 6)


def test_contact_models_select_the_right_rows():
    assert hard_contact_H().shape == (3, 6)
    assert soft_contact_H()[3, :] == sp.Matrix([[0, 0, 0, 0, 0, 1]])
    assert contact_H("frictionless") == sp.Matrix([[0, 0, 1, 0, 0, 0]])
    with pytest.raises(ValueError, match="unknown contact type"):
        contact_H("sticky")


def test_paper_typo_changes_exactly_the_two_printed_entries():
    right = left_finger(w, L, sp.eye(3)).wrench_map.T
    typo = left_finger(w, L, sp.eye(3), paper_typo=True).wrench_map.T
    changed = {(i, j) for i in range(6) for j in range(6) if right[i, j] != typo[i, j]}
    assert changed == set(PAPER_TYPO_ENTRIES)
    assert all(right[i, j] == 0 and typo[i, j] == 1 for i, j in PAPER_TYPO_ENTRIES)


QUESTIONS = {
    "Q1": ex.q1_direct_stiffness,
    "Q2": ex.q2_soft_finger_stiffness,
    "Q3": ex.q3_geometric_stiffness,
    "Q4": ex.q4_rolling_stiffness,
    "Q4r": ex.q4r_critical_radius,
}

AFFECTED = {
    "one_finger": ["Q1", "Q2", "Q3", "Q4"],
    "hard_contact": ["Q2"],
    "kq_for_joints": ["Q2"],
    "paper_typo": ["Q1", "Q2", "Q3", "Q4", "Q4r"],
    "transposed_blocks": ["Q3", "Q4"],
    "rolling_sign": ["Q4", "Q4r"],
    "rotations_first": ["Q1", "Q2", "Q3", "Q4"],
}


def _answer(result):
    return getattr(result, "answer", result)


@pytest.mark.parametrize("switch", sorted(AFFECTED))
def test_each_mistake_switch_runs_and_differs_where_it_should(switch):
    for qid, compute in QUESTIONS.items():
        if switch not in inspect.signature(compute).parameters:
            assert qid not in AFFECTED[switch], f"{qid} cannot have the mistake it should"
            continue
        right = sp.Matrix([_answer(compute())])
        wrong = sp.Matrix([_answer(compute(**{switch: True}))])
        differs = sp.simplify(right - wrong) != sp.zeros(*right.shape)
        assert differs == (qid in AFFECTED[switch]), qid


def test_missing_tip_compliance_makes_the_soft_contact_singular():
    with pytest.raises(SingularContactError, match="singular"):
        ex.q2_soft_finger_stiffness(no_tip_compliance=True)


def test_transposed_delta_blocks_flip_the_sign_of_kj():
    flipped = ex.q3_geometric_stiffness(transposed_blocks=True).answer
    assert same(flipped, -EQ30)


def test_twist_order_swaps_the_translation_and_rotation_blocks():
    swapped = ex.q1_direct_stiffness(rotations_first=True).answer
    assert same(swapped[:3, :3], EQ29[3:, 3:]) and same(swapped[:3, 3:], EQ29[3:, :3])
