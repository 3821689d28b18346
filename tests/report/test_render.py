"""Rendering (autograder/report/render.py): every format through its template, values shown
as the student wrote them, and the student view refused any other format."""

import json

import pytest

from autograder.grading.pipeline import judged
from autograder.report.render import render_report, self_check_report
from conftest import FIXTURES, reference_table, run_once


@pytest.fixture(scope="module")
def report(assignment, expected):
    captured = run_once(FIXTURES / "mistakes" / "one_finger.py", assignment)
    return judged(captured, assignment, reference_table(assignment, expected), reveal=True)


def test_each_format_holds_the_score_and_every_question(report):
    for fmt in ("text", "md", "html"):
        text = render_report(report, fmt)
        assert f"{report.score:g}" in text
        assert all(q.question.id in text for q in report.questions), fmt
    assert json.loads(render_report(report, "json"))["score"] == report.score


def test_html_escapes_and_shows_maths_as_mathml(report):
    html = render_report(report, "html")
    assert "<math" in html and "<script" not in html


def test_the_self_check_is_the_student_view_in_text_or_json_only(report):
    shown = json.loads(self_check_report(report, "json"))
    assert all("expected" not in q for q in shown["questions"])
    with pytest.raises(ValueError, match="text or json"):
        self_check_report(report, "html")


def decided(report, question, verdict, score, comment=""):
    from autograder.course.overrides import Decision, Override

    made = Override(report.submission, question, verdict, score, comment, "tara",
                    "2026-12-13T12:00:00")
    return report.decided({question: Decision(made, stale=False)})


def test_a_decision_on_a_missing_answer_is_not_contradicted_by_a_hint_to_give_one(report):
    q2 = next(q for q in report.questions if q.question.id == "Q2")
    assert "Assign it to one of" in q2.feedback  # the grader's own hint, undecided
    shown = decided(report, "Q2", "correct", 20, "answered in the PDF")
    for view in (shown, shown.student_view()):
        q2 = next(q for q in view.questions if q.question.id == "Q2")
        assert q2.feedback.startswith("Decided by ")
        assert "Assign it to one of" not in q2.feedback and "No answer was found" not in \
            q2.feedback
        assert "found before the decision follows." in q2.feedback
        assert "The grader found no answer (it looks for Kbtotal_soft, " in q2.feedback


def test_a_comment_or_note_that_ends_with_a_period_gets_no_second_one(report):
    shown = decided(report, "Q1", "correct", 20, "sign convention accepted.")
    for view in (shown, shown.student_view()):
        q1 = view.questions[0]
        assert "points: sign convention accepted. " in q1.feedback
        assert "accepted.." not in q1.feedback
        assert "sign convention accepted." in render_report(view, "md")


def test_an_accepted_special_case_is_not_accepted_twice(assignment):
    from autograder.grading.pipeline import grade
    from conftest import SAMPLES

    q1 = grade(SAMPLES / "dave_paper_notation.py", assignment).questions[0]
    assert "Accepted with: read k_a as ka, k_b as kb, k_c as kc, r as w; the special case " \
        "link = 1." in q1.feedback
    assert "accepted link" not in q1.feedback
