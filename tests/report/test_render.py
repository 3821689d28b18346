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
