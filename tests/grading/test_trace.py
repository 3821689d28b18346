"""Tracing a wrong answer to its first wrong step (autograder/grading/trace.py), on values
made from the reference's own intermediates: only the step changed on purpose may be named."""

import dataclasses

import sympy as sp

from autograder.grading.trace import Trace, trace
from autograder.judging.judge import Verdict
from autograder.sandbox import Value
from conftest import reference_table


def chain_values(assignment, expected, qid="Q1", changed=None):
    """The Kb script's values, step by step, named as the course names them, from the
    reference; ``changed`` maps a step id to a function applied to the reference's value."""
    question = assignment.question(qid)
    values = []
    for step in question.chain.steps:
        value = expected.step(qid, "answer", step.key, step.index)
        if changed and step.id in changed:
            value = changed[step.id](value)
        values.append(Value("Kb_left-finger.py", step.names[0], value))
    return question, values


def traced(assignment, expected, values, question, verdict_status="incorrect"):
    answer = Value("Kb_left-finger.py", "Kbtotal", sp.zeros(6, 6))
    values = [*values, answer]
    verdict = Verdict(question.id, "answer", verdict_status)
    return trace(question, question.parts[0], answer, verdict, values,
                 {("Kb_left-finger.py", "Kbtotal")}, reference_table(assignment, expected))


def test_the_first_changed_step_is_named_with_the_students_entries(assignment, expected):
    def slip(jacobian):  # entry (1,2) of the right finger's Jacobian with its sign flipped
        flipped = jacobian.as_mutable()
        flipped[0, 1] = -flipped[0, 1]
        return sp.ImmutableMatrix(flipped)

    question, values = chain_values(assignment, expected, changed={"jacobian[right]": slip})
    # the right finger's later steps, computed from the slip, are not the reference's either
    values = [v for v in values if v.name not in ("Cf2", "Kfp2", "Kp2", "Kb2")]
    found = traced(assignment, expected, values, question)
    assert found.first_wrong is not None
    assert found.first_wrong.step.id == "jacobian[right]"
    assert found.first_wrong.value.name == "Jq2"
    assert found.first_wrong.check.entries == ((0, 1),)


def test_a_wrong_step_whose_finger_term_is_right_is_not_where_the_answer_broke(assignment,
                                                                               expected):
    def slip(jacobian):  # the same slip, but the right finger's term Kb2 is found right
        flipped = jacobian.as_mutable()
        flipped[0, 1] = -flipped[0, 1]
        return sp.ImmutableMatrix(flipped)

    question, values = chain_values(assignment, expected, changed={"jacobian[right]": slip})
    found = traced(assignment, expected, values, question)
    assert found.first_wrong is None and found.chain_break.startswith("your Kb1 and Kb2")


def test_when_every_step_is_right_the_chain_breaks_after_the_last(assignment, expected):
    question, values = chain_values(assignment, expected)
    found = traced(assignment, expected, values, question)
    assert found.first_wrong is None
    assert found.chain_break == "your Kb1 and Kb2 are right; Kbtotal is not their sum"


def test_a_right_answer_reports_a_wrong_named_step_as_harmless(assignment, expected):
    question, values = chain_values(assignment, expected,
                                    changed={"Cf[left]": lambda c: c + sp.eye(6)})
    found = traced(assignment, expected, values, question, verdict_status="correct")
    assert [f.step.id for f in found.harmless] == ["Cf[left]"]


def test_nothing_is_traced_for_a_missing_answer_or_an_assignment_without_a_chain(
        assignment, expected):
    question, values = chain_values(assignment, expected)
    assert traced(assignment, expected, values, question, "missing") is None
    chainless = dataclasses.replace(question, chain=None)
    assert traced(assignment, expected, values, chainless) is None


def test_a_trace_with_nothing_to_say_is_empty():
    assert Trace() == Trace(None, None, (), None)
