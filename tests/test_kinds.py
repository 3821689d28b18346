"""Each kind of answer: how a student's value is read, compared and named when wrong."""

import pytest
import sympy as sp

from autograder.authoring.assignment import load_assignment
from autograder.authoring.catalogue import load_expected
from autograder.judging.judge import judge_part
from autograder.judging.kinds import KINDS, coerce

ANSWERS = '''
import sympy as sp

a, b, r, w = sp.symbols("a b r w")


def vector(*, flipped=False):
    return sp.Matrix([a, -b] if flipped else [a, b])


def expression():
    return a * b / (a + b)


def equation():
    return w / 2


def number():
    return sp.Rational(60)


def example():
    return sp.Matrix([1, 2])


def positive_sum(value):
    total = sum(value)
    return (total > 0, f"the entries add up to {total}")


def fragile(value):
    if value[0] != 1:  # right on its own example only
        raise ZeroDivisionError("a bug in the checker")
    return True, ""


def row():
    return sp.Matrix([[0, a]])
'''

TOML = '''
[mistakes.flipped]
text = "The second entry has the wrong sign."
switch = "flipped"

[mistakes.sign-flipped]
text = "Opposite sign."
relation = "negated"

[[question]]
id = "V"
title = "a vector"
points = 1
kind = "vector"
reference = "answers.py:vector"
names = ["v"]

[[question]]
id = "E"
title = "an expression"
points = 1
kind = "expression"
reference = "answers.py:expression"
names = ["e"]

[[question]]
id = "R"
title = "an equation"
points = 1
kind = "equation"
unknown = "r"
reference = "answers.py:equation"
names = ["rc"]

[[question]]
id = "N"
title = "a number"
points = 1
kind = "number"
tolerance = 0.01
reference = "answers.py:number"
names = ["n"]

[[question]]
id = "C"
title = "a checked answer"
points = 1
kind = "checked"
reference = "answers.py:example"
checker = "answers.py:positive_sum"
names = ["c"]

[[question]]
id = "F"
title = "a checker that fails"
points = 1
kind = "checked"
reference = "answers.py:example"
checker = "answers.py:fragile"
names = ["f"]

[[question]]
id = "M"
title = "a one-row matrix"
points = 1
reference = "answers.py:row"
names = ["m"]
'''


@pytest.fixture(scope="module")
def kinds(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kinds")
    (folder / "answers.py").write_text(ANSWERS, encoding="utf-8")
    (folder / "assignment.toml").write_text(TOML, encoding="utf-8")
    assignment = load_assignment(folder / "assignment.toml")
    return assignment, load_expected(assignment, folder / "cache")


a, b, r, w = sp.symbols("a b r w")


def judged(kinds, qid, value):
    assignment, expected = kinds
    question = assignment.question(qid)
    return judge_part(sp.sympify(value), question, question.parts[0], assignment, expected)


@pytest.mark.parametrize("value", [[a, b], sp.Matrix([a, b]), sp.Matrix([[a, b]])])
def test_a_vector_may_be_a_list_a_row_or_a_column(kinds, value):
    assert judged(kinds, "V", value).status == "correct"


def test_a_wrong_vector_names_its_entry_and_its_switched_mistake(kinds):
    verdict = judged(kinds, "V", [a, -b])
    assert verdict.status == "incorrect" and verdict.mistakes == ("flipped",)
    assert [d.place for d in verdict.diff] == ["entry 2"]


def test_a_vector_of_another_length_says_so_in_words_of_vectors(kinds):
    verdict = judged(kinds, "V", [a, b, a])
    assert verdict.shape_problem == ("expected a vector of 2 entries (a list, a row or a "
                                     "column), found a vector of 3 entries")


def test_an_expression_may_be_written_as_a_named_equation(kinds):
    assert judged(kinds, "E", sp.Eq(sp.Symbol("k"), 1 / (1 / a + 1 / b))).status == "correct"
    wrong = judged(kinds, "E", -a * b / (a + b))
    assert wrong.mistakes == ("sign-flipped",) and wrong.diff[0].place == ""


@pytest.mark.parametrize("value, status", [
    (w / 2, "correct"),
    (sp.Eq(r, w / 2), "correct"),
    (sp.Eq(2 * r, w), "correct"),        # linear in r: solved
    (sp.Eq(r - w / 2, 0), "correct"),
    (sp.Eq(r**2, w**2 / 4), "incorrect"),  # not linear: not read as a value of r
])
def test_an_equation_is_solved_for_its_unknown_when_linear(kinds, value, status):
    assert judged(kinds, "R", value).status == status


def test_a_number_is_judged_within_its_relative_tolerance(kinds):
    assert judged(kinds, "N", sp.Float(60.5)).status == "correct"
    assert judged(kinds, "N", sp.Float(61)).status == "incorrect"
    assert judged(kinds, "N", sp.Integer(-60)).mistakes == ("sign-flipped",)
    assert judged(kinds, "N", sp.oo).shape_problem == "expected a number, found a single " \
                                                     "expression"


def test_a_checked_answer_is_judged_by_the_checker_with_its_sentence(kinds):
    right = judged(kinds, "C", [3, -1])
    assert right.status == "correct" and right.details == ("the entries add up to 2",)
    wrong = judged(kinds, "C", [1, -3])
    assert wrong.status == "incorrect" and wrong.details == ("the entries add up to -2",)
    assert judged(kinds, "C", [a, 1]).status == "incorrect"  # numbers only


def test_a_checker_that_raises_leaves_the_question_to_a_person(kinds):
    from autograder.judging.judge import Judgements

    assignment, expected = kinds
    question = assignment.question("F")
    verdict = Judgements(assignment, expected).verdict(0, sp.sympify([3, 2]), question,
                                                       question.parts[0])
    assert verdict.status == "needs-review"
    assert "checker failed on this value (ZeroDivisionError" in verdict.notes[0]


def test_a_flat_list_is_a_one_row_matrix(kinds):
    assert judged(kinds, "M", [0, a]).status == "correct"


def test_every_kind_coerces_text_and_refuses_what_is_not_of_it(kinds):
    assignment, _ = kinds
    part = assignment.question("E").parts[0]
    assert coerce(part, "a*b/(a + b)") == a * b / (a + b)
    assert coerce(part, "not an expression (") is None
    assert set(KINDS) == {"matrix", "vector", "expression", "equation", "number", "integer",
                          "table", "checked"}
