"""Binding picks each question's value by name, file name and content, once each."""

import sympy as sp

from autograder.authoring.assignment import file_questions
from autograder.grading.bind import bind as bind_with_table
from autograder.sandbox import Capture, FileRun, Refusal, Value
from conftest import reference_table


def bind(capture: Capture, assignment, expected):
    return bind_with_table(capture, assignment, reference_table(assignment, expected))


def unusable(capture, question, part, assignment, expected):
    """Why binding did not use the values named like ``part``'s answer (it has none)."""
    return bind(capture, assignment, expected).unused.get((question.id, part.name), ())


def capture_of(*values: Value) -> Capture:
    files = sorted({v.file for v in values})
    runs = tuple(FileRun(f, tuple(v for v in values if v.file == f), (), "", 0, 0.0)
                 for f in files)
    return Capture("synthetic", runs, ())


def test_file_names_point_at_questions(assignment):
    assert file_questions("Kb_left-finger.py", assignment) == {"Q1"}
    assert file_questions("Kb_soft.py", assignment) == {"Q2"}
    assert file_questions("Kj_rolling.py", assignment) == {"Q4", "Q4r"}
    assert file_questions("homework.py", assignment) == set()


def test_a_reused_name_goes_to_the_question_its_file_points_at(assignment, expected):
    q1, q2 = expected.answer("Q1", "answer"), expected.answer("Q2", "answer")
    answers = bind(capture_of(Value("Kb_soft.py", "Kbtotal", q2), Value("Kb.py", "Kbtotal", q1)),
                   assignment, expected)
    assert answers.get("Q1", "answer").source.file == "Kb.py"
    assert answers.get("Q2", "answer").source.file == "Kb_soft.py"


def test_a_value_answers_one_question_only(assignment, expected):
    answers = bind(capture_of(Value("solution.py", "Kbtotal", expected.answer("Q1", "answer"))),
                   assignment, expected)
    assert answers.get("Q1", "answer") is not None
    assert answers.get("Q2", "answer") is None


def test_an_unnamed_matrix_is_bound_by_its_content(assignment, expected):
    answers = bind(capture_of(Value("work.py", "K_geometric", expected.answer("Q3", "answer")),
                              Value("work.py", "junk", sp.eye(6))), assignment, expected)
    found = answers.get("Q3", "answer")
    assert found.how == "content" and found.source.name == "K_geometric"


def test_a_known_mistake_is_bound_by_content_only_from_its_questions_file(
        assignment, expected):
    left_only = expected.catalog("Q1", "answer")[0].value
    answers = bind(capture_of(Value("Kb_left.py", "K_left", left_only)), assignment, expected)
    assert answers.get("Q1", "answer").source.name == "K_left"
    # the same matrix in a file about nothing in particular is not taken as an attempt
    answers = bind(capture_of(Value("work.py", "K_left", left_only)), assignment, expected)
    assert answers.get("Q1", "answer") is None and answers.get("Q2", "answer") is None


def test_scalars_are_never_bound_by_content(assignment, expected):
    answers = bind(capture_of(Value("work.py", "w", sp.Symbol("w"))), assignment, expected)
    assert answers.get("Q4r", "answer") is None


def test_names_match_without_case_or_underscores_as_a_last_resort(assignment, expected):
    answers = bind(capture_of(Value("x.py", "KB_TOTAL", expected.answer("Q1", "answer"))),
                   assignment, expected)
    assert answers.get("Q1", "answer").source.name == "KB_TOTAL"


def test_the_latest_value_of_a_name_wins(assignment, expected):
    answers = bind(capture_of(Value("a.py", "Kjtotal", sp.zeros(6)),
                              Value("a.py", "Kjtotal", expected.answer("Q3", "answer"))),
                   assignment, expected)
    assert answers.get("Q3", "answer").value == expected.answer("Q3", "answer")


def test_a_shared_name_is_not_lent_to_a_question_its_file_does_not_point_at(
        assignment, expected):
    one_finger = expected.catalog("Q1", "answer")[0].value
    answers = bind(capture_of(Value("Kb_left-finger.py", "Kbtotal", one_finger),
                              Value("week3.ipynb", "Kbtotal", one_finger, cell=3, section="Q1")),
                   assignment, expected)
    assert answers.get("Q1", "answer") is not None
    assert answers.get("Q2", "answer") is None  # Q2 accepts "Kbtotal", but both copies are Q1's


def test_a_missing_answer_says_why_the_value_of_its_name_was_not_used(assignment, expected):
    question = assignment.question("Q1")
    q1 = question.parts[0]
    wrong_kind = capture_of(Value("cheat.py", "Kbtotal", "correct"))
    assert unusable(wrong_kind, question, q1, assignment, expected) == (
        "Kbtotal in cheat.py, but it is the text 'correct', not a 6x6 matrix",)
    refused = Capture("synthetic", (FileRun("big.py", (), (), "", 0, 0.0, refused=(
        Refusal("big.py", "Kb", "matrix larger than 4096 entries"),
        Refusal("big.py", "Kbtotal", "value has more than 200000 nodes"))),), ())
    # the name the question prefers is the one explained
    assert unusable(refused, question, q1, assignment, expected) == (
        "Kbtotal in big.py, but it could not be read (value has more than 200000 nodes)",)
    assert unusable(capture_of(Value("ok.py", "unrelated", "text")), question, q1,
                    assignment, expected) == ()


def test_a_spring_constant_is_not_the_stiffness_matrix_of_the_same_name(assignment, expected):
    # ka, kb, kc = symbols("ka kb kc"): kb matches the answer name Kb but is a parameter
    capture = capture_of(Value("Kb_left-finger.py", "kb", sp.Symbol("kb")))
    assert bind(capture, assignment, expected).get("Q1", "answer") is None
    assert unusable(capture, assignment.question("Q1"), assignment.question("Q1").parts[0],
                    assignment, expected) == ()
    # a scalar under the answer's name, not a symbol of its own name, is still explained
    capture = capture_of(Value("Kb_left-finger.py", "Kb", sp.Symbol("ka") * 2))
    assert unusable(capture, assignment.question("Q1"), assignment.question("Q1").parts[0],
                    assignment, expected) == (
        "Kb in Kb_left-finger.py, but it is a single expression, not a 6x6 matrix",)


def test_a_missing_answer_says_when_its_file_holds_only_a_step_of_that_name(assignment,
                                                                            expected):
    question = assignment.question("Q1")
    capture = capture_of(Value("Q1.py", "Kb1", expected.answer("Q1", "answer")))
    assert bind(capture, assignment, expected).get("Q1", "answer") is None
    assert unusable(capture, question, question.parts[0], assignment, expected) == (
        "Kb1 in Q1.py, but that name is read as a step of the computation (the left "
        "finger's term of Kb), never as an answer",)
    # in a file meant for another question it is only that question's step: nothing to say
    assert unusable(capture_of(Value("Kj.py", "Kb1", expected.answer("Q1", "answer"))),
                    question, question.parts[0], assignment, expected) == ()


def test_an_intermediate_step_is_never_an_answer(assignment, expected):
    one_finger = expected.catalog("Q1", "answer")[0].value
    answers = bind(capture_of(Value("Kb_left-finger.py", "Kb2", one_finger)), assignment,
                   expected)
    assert answers.bound == {}


def test_a_right_answer_under_another_questions_name_moves_there_and_says_so(
        assignment, expected):
    answers = bind(capture_of(Value("Kb_left-finger.py", "Kbtotal",
                                    expected.answer("Q2", "answer"))), assignment, expected)
    assert answers.get("Q1", "answer") is None
    assert answers.get("Q2", "answer").source.name == "Kbtotal"
    moved = "Kbtotal in Kb_left-finger.py is the answer to Q2, not to Q1"
    assert moved in answers.notes["Q1"] and moved in answers.notes["Q2"]


def test_a_name_defined_in_two_files_is_reported(assignment, expected):
    q3 = expected.answer("Q3", "answer")
    answers = bind(capture_of(Value("Kj.py", "Kjtotal", q3), Value("old_Kj.py", "Kjtotal", q3)),
                   assignment, expected)
    graded = answers.get("Q3", "answer").source.file
    other = ({"Kj.py", "old_Kj.py"} - {graded}).pop()
    assert (f"Kjtotal is also defined in {other}; the one graded is in {graded}"
            in answers.notes["Q3"])


def test_an_earlier_value_of_a_name_answers_the_question_it_points_at_when_the_later_moved_on(
        assignment, expected):
    one_finger = expected.catalog("Q1", "answer")[0].value
    answers = bind(capture_of(Value("week3.ipynb", "Kbtotal", one_finger, cell=0),
                              Value("week3.ipynb", "Kbtotal", expected.answer("Q2", "answer"),
                                    cell=1)), assignment, expected)
    assert answers.get("Q2", "answer").source.cell == 1
    assert answers.get("Q1", "answer").source.cell == 0  # Q1's attempt, wrong, still graded
