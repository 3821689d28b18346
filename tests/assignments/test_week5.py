"""Week 5 (rolling contact) through every command, as a second assignment built only from
data: its toml, its reference package, its masters and its samples."""

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from assignment import bundled
from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from conftest import gradebook_rows, graspgrade

WEEK5 = bundled()["week5"]
SAMPLES = WEEK5.parent / "samples"


@pytest.fixture(scope="module")
def week5():
    return load_assignment(WEEK5)


def verdicts(report):
    return {q.question.id: (q.verdict, q.mistakes) for q in report.questions}


def test_a_right_hand_in_scores_full_marks(week5):
    report = grade(SAMPLES / "ana.py", week5)
    assert report.score == report.max_score == 100
    assert "radius 4" in report.questions[-1].feedback  # the checker's own sentence


def test_the_inward_normal_is_named_wherever_it_shows(week5):
    found = verdicts(grade(SAMPLES / "ben_inward_normal.py", week5))
    for qid in ("Q1", "Q3", "Q4"):
        assert "inward-normal" in found[qid][1], qid
    assert found["Q2"][0] == found["Q5"][0] == found["Q6"][0] == "correct"


def test_lists_paper_symbols_and_a_number_within_its_tolerance_are_accepted(week5):
    report = grade(SAMPLES / "dan_lists.py", week5)
    assert all(q.verdict == "correct" for q in report.questions), verdicts(report)
    feedback = {q.question.id: q.feedback for q in report.questions}
    assert "read r as rho" in feedback["Q1"] and "tolerance of 0.01" in feedback["Q5"]


def test_a_notebook_with_the_missing_cos_and_a_straight_line(week5):
    report = grade(SAMPLES / "chloe.ipynb", week5)
    found = verdicts(report)
    assert found["Q1"] == ("partial", ("metric-without-cos",))
    assert found["Q4"] == ("partial", ("metric-without-cos",))
    assert found["Q6"][0] == "incorrect"
    q6 = next(q for q in report.questions if q.question.id == "Q6")
    assert "straight line" in q6.feedback


def test_demo_grades_the_week5_samples_and_its_starter(tmp_path):
    result = graspgrade("demo", "--assignment", "week5", "--out", tmp_path)
    assert "Week 5: rolling contact" in result.output
    lines = {line.split()[0]: line for line in result.output.splitlines() if line.strip()}
    assert "100/100" in lines["ana"].replace(" ", "")
    assert "unmodified_starters" in lines
    assert (tmp_path / "ana.html").is_file()


def test_handout_builds_and_self_tests_the_week5_masters(tmp_path):
    result = graspgrade("handout", "--assignment", "week5", "--out", tmp_path, "--solutions")
    assert "rolling_contact.py" in result.output
    handout = (tmp_path / "handout.md").read_text(encoding="utf-8")
    assert "Montana" in handout and "Cutkosky" not in handout
    assert "BEGIN SOLUTION" not in (tmp_path / "rolling_contact.py").read_text(encoding="utf-8")
    assert grade(tmp_path / "solutions" / "rolling_contact.py",
                 load_assignment(WEEK5)).score == 100


def test_batch_grades_a_week5_class(tmp_path):
    folder = tmp_path / "class"
    shutil.copytree(SAMPLES, folder)
    graspgrade("batch", folder, "--out", tmp_path / "out", "--assignment", "week5")
    rows = gradebook_rows(tmp_path / "out")
    assert float(rows["ana"]["total"]) == 100
    assert rows["chloe"]["Q6 verdict"] == "incorrect"


def test_the_gradescope_package_carries_and_grades_the_assignment(tmp_path):
    package = tmp_path / "autograder.zip"
    graspgrade("gradescope", "--package", package, "--assignment", "week5")
    with zipfile.ZipFile(package) as zf:
        names = set(zf.namelist())
        assert {"assignment/assignment.toml", "assignment/handout/handout.toml"} <= names
        assert not any(n.startswith("assignment/samples") for n in names)
        assert "assignment/assignment.toml" in zf.read("run_autograder").decode()
        zf.extractall(tmp_path / "root" / "source")
    (tmp_path / "root" / "submission").mkdir()
    shutil.copy(SAMPLES / "ana.py", tmp_path / "root" / "submission")
    env = {**os.environ, "GRASPGRADE_GRADESCOPE_ROOT": str(tmp_path / "root"),
           "GRASPGRADE_BIN": str(Path(sys.executable).parent / "graspgrade")}
    subprocess.run(["bash", str(tmp_path / "root" / "source" / "run_autograder")], env=env,
                   check=True, capture_output=True, timeout=300)
    results = json.loads((tmp_path / "root" / "results" / "results.json").read_text())
    assert [t["name"][:3] for t in results["tests"]] == ["Q1:", "Q2:", "Q3:", "Q4:", "Q5:",
                                                         "Q6:"]
    assert results["score"] == 100
