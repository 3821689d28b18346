"""The judge accepts the right answer however it is written and rejects everything else.

The self-test generates variants from the reference itself: rewritten forms that must be
judged correct, and one-entry changes that must be judged incorrect at exactly that entry.
"""

import itertools

import pytest
import sympy as sp

from autograder.judging.compare import compare, readings
from autograder.judging.kinds import coerce
from conftest import judge_value

w, link, r, fn, ka, kb, kc, kq = sp.symbols("w link r fn ka kb kc kq")
MATRIX_QUESTIONS = ["Q1", "Q2", "Q3", "Q4"]


def judge(value, qid, assignment, expected, part="answer"):
    question = assignment.question(qid)
    return judge_value(value, question, next(p for p in question.parts if p.name == part),
                       assignment, expected)


def rewritten_forms(K):
    """Correct answers in other clothes."""
    yield "expanded", K.applyfunc(sp.expand)
    yield "factored", K.applyfunc(sp.factor)
    yield "over a common denominator", K.applyfunc(sp.together)
    yield "link = 1", K.subs(link, 1)
    yield "unevaluated product", K.applyfunc(lambda e: sp.Mul(e, link, 1 / link, evaluate=False))
    yield "mutable matrix", sp.Matrix(K)
    yield "nested list", K.tolist()
    yield "floats", K.applyfunc(lambda e: e.evalf())
    if r in K.free_symbols:  # paper notation: r half-width, R the fingertip radius
        yield "paper notation", K.xreplace({r: sp.Symbol("R"), w: sp.Symbol("r")})
    else:
        yield "paper notation", K.xreplace({w: sp.Symbol("r"), link: sp.Symbol("L")})
    yield "subscripted names", K.xreplace({s: sp.Symbol(f"{s.name[0]}_{s.name[1:]}")
                                           for s in K.free_symbols if s.name in
                                           ("ka", "kb", "kc", "kq", "fn")})


@pytest.mark.parametrize("qid", MATRIX_QUESTIONS)
def test_self_test_rewritten_reference_answers_are_all_correct(qid, assignment, expected):
    K = expected.answer(qid, "answer")
    for style, value in rewritten_forms(K):
        verdict = judge(value, qid, assignment, expected)
        assert verdict.status == "correct", (qid, style, verdict)


def one_entry_changes(K):
    """Wrong answers that differ from the right one in a single entry."""
    nonzero = [(i, j) for i, j in itertools.product(range(6), repeat=2) if K[i, j] != 0]
    zero = [(i, j) for i, j in itertools.product(range(6), repeat=2) if K[i, j] == 0]
    for i, j in nonzero[:4]:
        yield (i, j), lambda e: e + 1
        yield (i, j), lambda e: 2 * e
        yield (i, j), lambda e: e.xreplace({w: link}) if e.has(w) else -e
    for i, j in zero[:3]:
        yield (i, j), lambda e: e + w


@pytest.mark.parametrize("qid", MATRIX_QUESTIONS)
def test_self_test_one_changed_entry_is_always_caught_at_that_entry(qid, assignment, expected):
    K = expected.answer(qid, "answer")
    for (i, j), change in one_entry_changes(K):
        wrong = K.as_mutable()
        wrong[i, j] = change(wrong[i, j])
        verdict = judge(wrong, qid, assignment, expected)
        assert verdict.status == "incorrect", (qid, i, j)
        assert [(d.row, d.col) for d in verdict.diff] == [(i, j)]


def test_critical_radius_is_accepted_in_every_form(assignment, expected):
    for value in (w, sp.Eq(r, w), [w], "r = w", "w", sp.Eq(sp.Symbol("R"), sp.Symbol("r"))):
        assert judge(value, "Q4r", assignment, expected).status == "correct", value


def test_readings_are_stated_and_kept_one_to_one(assignment, expected):
    verdict = judge(expected.answer("Q4", "answer").xreplace(
        {r: sp.Symbol("R"), w: sp.Symbol("r")}), "Q4", assignment, expected)
    assert verdict.reading == {"R": "r", "r": "w"}
    assert "read R as r, r as w" in verdict.notes
    # two student symbols may never be read as the same reference symbol
    for reading in readings({"r", "R", "W"}, {"w", "r"}, assignment.aliases):
        assert len(set(reading.values())) == len(reading)


def test_specialisations_are_applied_only_where_the_student_dropped_the_symbol(
        assignment, expected):
    K = expected.answer("Q1", "answer")
    paper = judge(K.subs(link, 1), "Q1", assignment, expected)
    assert paper.status == "correct" and "the special case link = 1" in paper.notes
    # keeping link but getting its power wrong is not excused by link = 1
    wrong = K.applyfunc(lambda e: sp.cancel(e * link))
    assert judge(wrong, "Q1", assignment, expected).status == "incorrect"


def test_q2_may_keep_three_joint_springs(assignment, expected):
    from reference.grasp.contacts import soft_contact_H
    from reference.grasp.example2 import fingers
    from reference.grasp.stiffness import direct_stiffness, tip_compliance

    three = sum((direct_stiffness(f, soft_contact_H(), tip_compliance(kq)).Kb
                 for f in fingers()), sp.zeros(6, 6))
    verdict = judge(three, "Q2", assignment, expected)
    assert verdict.status == "correct"
    assert "the special case kb = ka" in verdict.notes
    assert "the special case kc = ka" in verdict.notes


def test_floats_are_rationalised_or_compared_within_tolerance(assignment, expected):
    K = expected.answer("Q1", "answer")
    noisy = K + sp.ones(6, 6) * sp.Float(6e-17) * kb
    assert judge(noisy, "Q1", assignment, expected).status == "correct"
    irrational = K.xreplace({w: sp.sqrt(2)}).evalf()
    assert judge(irrational, "Q1", assignment, expected).status == "incorrect"
    off = K.as_mutable()
    off[0, 0] = off[0, 0] * sp.Float(1 + 1e-6)
    assert judge(off, "Q1", assignment, expected).status == "incorrect"


def test_undecidable_entries_go_to_review_not_to_a_wrong_verdict(assignment, expected):
    K = expected.answer("Q3", "answer").as_mutable()
    K[1, 1] = K[1, 1] + sp.sqrt(w**2) - w  # zero for the positive w of the tests, not always
    verdict = judge(K, "Q3", assignment, expected)
    assert verdict.status == "needs-review"
    assert "(2,2)" in verdict.notes[0]


def test_comparison_proves_difference_with_exact_points():
    a = sp.ImmutableMatrix([[w**2 - 1, 0]])
    b = sp.ImmutableMatrix([[(w - 1) * (w + 1), w - w]])
    assert compare(a, b).equal is True
    assert compare(a, sp.ImmutableMatrix([[w**2, 0]])).differing == ((0, 0),)


def test_wrong_shapes_are_described(assignment, expected):
    verdict = judge(sp.eye(3), "Q1", assignment, expected)
    assert verdict.status == "incorrect"
    assert verdict.shape_problem == "expected a 6x6 matrix, found a 3x3 matrix"
    q1, q5 = assignment.question("Q1").parts[0], assignment.question("Q5").part("min_fingers")
    assert coerce(q1, w) is None and coerce(q5, sp.Float(6.0)) == 6


def test_finger_tables_compare_exactly(assignment, expected):
    table = expected.answer("Q5", "table")
    assert judge(table.tolist(), "Q5", assignment, expected, "table").status == "correct"
    feasible = [[c >= 0 for c in row] for row in table.tolist()]
    assert judge([[sp.true if f else sp.false for f in row] for row in feasible], "Q5",
                 assignment, expected, "table").status == "correct"
    wrong = table.as_mutable()
    wrong[3, 4] = 1
    verdict = judge(wrong, "Q5", assignment, expected, "table")
    assert verdict.status == "incorrect" and [(d.row, d.col) for d in verdict.diff] == [(3, 4)]
    assert judge(sp.Integer(5), "Q5", assignment, expected, "min_fingers").status == "incorrect"


def test_the_critical_radius_may_be_written_either_way_round(assignment, expected):
    for written in (sp.Eq(r, w), sp.Eq(w, r, evaluate=False), "w = r", "r = w"):
        assert judge(written, "Q4r", assignment, expected).status == "correct", written
