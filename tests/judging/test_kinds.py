"""Each kind of answer: how a student's value is read, compared and named when wrong."""

import json

import pytest
import sympy as sp

from autograder.authoring.assignment import load_assignment
from autograder.authoring.catalogue import load_catalogue
from autograder.judging.kinds import BUILTIN, coerce
from conftest import judge_value, reference_table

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
    return assignment, load_catalogue(assignment, folder / "cache")


a, b, r, w = sp.symbols("a b r w")


def judged(kinds, qid, value):
    assignment, expected = kinds
    question = assignment.question(qid)
    return judge_value(sp.sympify(value), question, question.parts[0], assignment, expected)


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

    assignment, expected = kinds
    question = assignment.question("F")
    verdict = reference_table(assignment, expected).verdict(0, sp.sympify([3, 2]), question,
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
    assert set(BUILTIN) == {"matrix", "vector", "expression", "equation", "number", "integer",
                          "table", "checked", "written"}


DIRECTION_KIND = '''
"""A direction: any positive multiple of the answer's vector is right."""

import sympy as sp

from autograder.judging.kinds.base import EntryDiff, Kind, Outcome, as_matrix, item


def unit(vector):
    length = sp.sqrt(sum(e**2 for e in vector))
    return [sp.N(e / length, 20) for e in vector]


class Direction(Kind):
    name, noun, structured = "direction", "direction", True

    def coerce(self, value, part):
        found = as_matrix(value) if not isinstance(value, list) else as_matrix([value])
        if found is None or 1 not in found.shape or not all(e.is_number for e in found):
            return None
        return list(found)

    def wanted(self, answer, part):
        return f"a direction of {len(answer)} numbers"

    def shape(self, got, answer):
        return None if len(got) == len(answer) else f"{len(got)} numbers"

    place = staticmethod(item)

    def outline(self, value):
        return len(value)

    def stand_in(self, outline):
        return [0] * outline

    def same(self, got, want, part, functions):
        same = all(abs(a - b) < 1e-9 for a, b in zip(unit(got), unit(list(want))))
        return Outcome(same, () if same else (EntryDiff(0, 0, got, want),))

    def seal(self, seal, context, value, part):
        return {"unit": seal.digest("direction", context, [f"{e:.9f}" for e in unit(value)])}

    def same_sealed(self, got, sealed, seal, context, part):
        same = seal.digest("direction", context, [f"{e:.9f}" for e in unit(got)]) == \\
            sealed["unit"]
        return Outcome(same, () if same else (EntryDiff(0, 0, got, None),))


KIND = Direction()
'''

DIRECTION_TOML = '''
[assignment]
id = "directions"

[kinds]
direction = "direction_kind.py"

[[question]]
id = "D"
title = "the direction of the grasp force"
points = 2
kind = "direction"
reference = "answers.py:direction"
names = ["d"]
'''


def test_a_new_kind_from_its_own_module_grades_touching_no_other_file(tmp_path):
    """A kind defined in a module beside an assignment's toml, and nowhere else: the full
    grader (from the command line) and the student kit's sealed key both judge by it."""
    from conftest import graspgrade, sealed_table

    from autograder.authoring.keybuilder import build_key
    from autograder.judging.key import SealedKey

    folder = tmp_path / "directions"
    folder.mkdir()
    (folder / "direction_kind.py").write_text(DIRECTION_KIND, encoding="utf-8")
    (folder / "answers.py").write_text("import sympy as sp\n\ndef direction():\n"
                                       "    return sp.Matrix([3, 4])\n", encoding="utf-8")
    (folder / "assignment.toml").write_text(DIRECTION_TOML, encoding="utf-8")
    right, wrong = tmp_path / "right.py", tmp_path / "wrong.py"
    right.write_text("d = [0.6, 0.8]\n", encoding="utf-8")
    wrong.write_text("d = [4, 3]\n", encoding="utf-8")
    for path, verdict in ((right, "correct"), (wrong, "incorrect")):
        report = json.loads(graspgrade("grade", "--format", "json", "--assignment", folder,
                                       path).output)
        assert report["questions"][0]["verdict"] == verdict, report
    assignment = load_assignment(folder / "assignment.toml")
    question = assignment.question("D")
    assert question.parts[0].answer_kind.name == "direction"
    key = SealedKey(build_key(assignment, load_catalogue(assignment, tmp_path / "cache")),
                    assignment)
    kit = sealed_table(assignment, key)
    assert kit.verdict(0, [sp.Float(6), sp.Float(8)], question, question.parts[0]).status == \
        "correct"
    assert kit.verdict(1, [sp.Integer(4), sp.Integer(3)], question,
                       question.parts[0]).status == "incorrect"


def test_a_kind_no_module_defines_is_refused_by_name(tmp_path):
    from autograder.authoring.assignment import AssignmentError

    (tmp_path / "answers.py").write_text("def direction():\n    return 1\n", encoding="utf-8")
    (tmp_path / "assignment.toml").write_text(DIRECTION_TOML.replace(
        'direction = "direction_kind.py"\n', ""), encoding="utf-8")
    with pytest.raises(AssignmentError, match="kind 'direction' is not one of matrix, vector"):
        load_assignment(tmp_path / "assignment.toml")
    (tmp_path / "direction_kind.py").write_text("KIND = 3\n", encoding="utf-8")
    (tmp_path / "assignment.toml").write_text(DIRECTION_TOML, encoding="utf-8")
    with pytest.raises(AssignmentError, match="direction_kind.py'.*defines no KIND"):
        load_assignment(tmp_path / "assignment.toml")
