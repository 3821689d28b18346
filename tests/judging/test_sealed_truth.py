"""The kit's truth (autograder/judging/sealed_truth.py) answers what the judge asks as the
reference's does, from hashes alone: agreement, where a value differs, a hidden scale
factor, a swapped symbol, and a kind's own sealed comparison."""

import pytest
import sympy as sp

from autograder.judging.reference_truth import ReferenceTruth
from autograder.judging.sealed_truth import KIT_ONLY, SealedTruth
from conftest import sealed_graders

ka, kb, kc, w, link = sp.symbols("ka kb kc w link")


@pytest.fixture(scope="module")
def truths():
    assignment, expected, key = sealed_graders()["week3"]
    question = assignment.question("Q1")
    return (question, question.parts[0], ReferenceTruth(assignment, expected),
            SealedTruth(key), expected.answer("Q1", "answer"))


def both(truths, ask):
    question, part, reference, sealed, _ = truths
    return ask(reference, reference.answer(question, part)), ask(sealed, sealed.answer(
        question, part))


def test_the_answer_agrees_with_itself_and_a_changed_entry_is_found(truths):
    *_, answer = truths
    changed = answer.as_mutable()
    changed[0, 0] += ka
    changed = sp.ImmutableMatrix(changed)
    for truth_says in both(truths, lambda t, target: (
            t.agree(answer, target, (), prove=False).equal,
            t.agree(changed, target, (), prove=False).equal,
            t.differing(changed, target, ()))):
        assert truth_says == (True, False, ((0, 0),))


def test_a_scale_factor_is_found_but_only_the_reference_says_it(truths):
    *_, answer = truths
    reference, sealed = both(truths, lambda t, target: t.scaled(3 * answer, target, ()))
    assert reference == ("the factor is 3",) and sealed == ()
    assert both(truths, lambda t, target: t.scaled(-answer, target, ())) == (None, None)


def test_a_symbol_in_another_ones_place_is_found_both_ways(truths):
    *_, answer = truths
    swapped = answer.xreplace({kc: kb})
    assert both(truths, lambda t, target: t.swapped(swapped, target, (), "kc", "kb")) == \
        (True, True)
    assert both(truths, lambda t, target: t.swapped(swapped, target, (), "ka", "kb")) == \
        (False, False)


def test_the_kit_never_reveals_an_entry_and_its_stand_in_keeps_only_zeros(truths):
    question, part, reference, sealed, answer = truths
    assert not sealed.reveals and reference.reveals
    assert sealed.entry(sealed.answer(question, part), (), (0, 0)) is None
    stand_in = sealed.stand_in(question, part)
    assert [e == 0 for e in stand_in] == [e == 0 for e in answer]
    assert not stand_in.free_symbols & {ka, kb, kc, w}


def test_a_checked_answer_is_left_to_the_hand_in():
    assignment, _, key = sealed_graders()["week5"]
    checked = [(q, p) for q in assignment.questions for p in q.parts if p.kind == "checked"]
    assert checked
    truth = SealedTruth(key)
    for question, part in checked:
        assert truth.answer(question, part) is None
        assert truth.outcome(sp.ImmutableMatrix([1]), None, question, part, {}) is None
    assert truth.unjudged == KIT_ONLY
