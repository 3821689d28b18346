"""A bonus question (`bonus = true`): its points add to the score but not to the maximum, in
every output: the report, the JSON, the batch's gradebook, the exports and Gradescope."""

import csv
import io
import json
import shutil

import pytest
from click.testing import CliRunner

from autograder.authoring.assignment import AssignmentError, load_assignment
from autograder.cli.main import main
from autograder.course.gradescope import results_json
from autograder.grading.pipeline import grade
from autograder.report.render import render_report
from conftest import FIXTURES, SAMPLES

COURSE = FIXTURES / "course" / "complete"   # the course's Q1-Q4, right; no Q5


@pytest.fixture(scope="module")
def everything(assignment):
    """A sample that answers every question, Q5 too, graded once for the module."""
    return grade(SAMPLES / "dave_paper_notation.py", assignment)


def test_week3_scores_q1_to_q4_out_of_100_and_q5_above_it(assignment, everything):
    assert assignment.max_score == 100
    assert [q.id for q in assignment.questions if q.bonus] == ["Q5"]
    course = grade(COURSE, assignment)
    assert (course.score, course.max_score) == (100, 100)
    assert (everything.score, everything.max_score) == (110, 100)


def test_the_reports_say_which_question_is_the_bonus(everything):
    report = everything
    note = "Q5 is a bonus: its points add to the score, not to the maximum"
    for fmt in ("text", "md", "html"):
        assert note in render_report(report, fmt), fmt
    text = render_report(report, "text")
    assert "Score: 110 / 100" in text and "(Kim's counting rule) (bonus)" in text
    shown = json.loads(render_report(report, "json"))
    assert (shown["score"], shown["max_score"]) == (110, 100)
    assert {q["id"]: q["bonus"] for q in shown["questions"]}["Q5"] is True


def test_gradescope_counts_the_bonus_as_extra_credit(assignment, everything):
    results = results_json(everything, assignment)
    q5 = next(t for t in results["tests"] if t["name"].startswith("Q5"))
    assert q5["max_score"] == 0 and q5["score"] == 10 and "(bonus, up to 10 points)" in q5["name"]
    assert sum(t["max_score"] for t in results["tests"]) == 100
    assert results["score"] == 110


def test_a_batch_and_its_exports_hold_a_total_above_the_maximum(assignment, tmp_path):
    folder, out = tmp_path / "class", tmp_path / "out"
    folder.mkdir()
    shutil.copy(SAMPLES / "dave_paper_notation.py", folder / "dave_1234_5678_dave.py")
    shutil.copytree(COURSE, folder / "course")
    result = CliRunner().invoke(main, ["batch", str(folder), "--out", str(out)])
    assert result.exit_code == 0, result.output
    rows = {r["submission"]: r for r in csv.DictReader(
        io.StringIO((out / "gradebook.csv").read_text(encoding="utf-8")))}
    assert {s: r["total"] for s, r in rows.items()} == {"dave_1234": "110", "course": "100"}
    grades = json.loads((out / "grades.json").read_text(encoding="utf-8"))
    assert grades["max_score"] == 100
    assert [q["id"] for q in grades["questions"] if q["bonus"]] == ["Q5"]
    exported = CliRunner().invoke(main, ["export", str(out), "--to", "canvas",
                                         "--out", str(tmp_path / "canvas.csv")])
    assert exported.exit_code == 0, exported.output
    table = list(csv.reader(io.StringIO((tmp_path / "canvas.csv").read_text(encoding="utf-8"))))
    assert table[1][-1] == "100"                         # the points possible
    assert "110" in [line[-1] for line in table[2:]]     # and a score above them


@pytest.mark.parametrize("value", ['"yes"', "1"])
def test_bonus_must_be_true_or_false(tmp_path, value):
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    text = text.replace("bonus = true ", f"bonus = {value} ")
    (tmp_path / "assignment.toml").write_text(text, encoding="utf-8")
    with pytest.raises(AssignmentError, match="bonus"):
        load_assignment(tmp_path / "assignment.toml")
