"""Binding picks each question's value by name, file name and content, once each."""

import sympy as sp

from autograder.bind import bind as bind_with_table, file_questions, unusable
from autograder.judge import Judgements
from autograder.run import Capture, FileRun, Refusal, Value


def bind(capture: Capture, assignment, expected):
    return bind_with_table(capture, assignment, Judgements(assignment, expected))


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


def test_a_missing_answer_says_why_the_value_of_its_name_was_not_used(assignment):
    q1 = assignment.question("Q1").parts[0]
    wrong_kind = capture_of(Value("cheat.py", "Kbtotal", "correct"))
    assert unusable(wrong_kind, q1) == (
        "Kbtotal in cheat.py, but it is the text 'correct', not a 6x6 matrix",)
    refused = Capture("synthetic", (FileRun("big.py", (), (), "", 0, 0.0, refused=(
        Refusal("big.py", "Kb", "matrix larger than 4096 entries"),
        Refusal("big.py", "Kbtotal", "value has more than 200000 nodes"))),), ())
    # the name the question prefers is the one explained
    assert unusable(refused, q1) == (
        "Kbtotal in big.py, but it could not be read (value has more than 200000 nodes)",)
    assert unusable(capture_of(Value("ok.py", "unrelated", "text")), q1) == ()
