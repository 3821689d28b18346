"""`graspgrade handout` builds starters and solutions from masters, and tests them first."""

import shutil

import nbformat
import pytest
from click.testing import CliRunner

from autograder.authoring.handout import generate
from autograder.authoring.masters import (HandoutError, default_masters, load_spec,
                                          percent_cells, resolve)
from autograder.cli.main import main


@pytest.fixture(scope="module")
def handout(tmp_path_factory):
    out = tmp_path_factory.mktemp("handout")
    result = CliRunner().invoke(main, ["handout", "--out", str(out), "--solutions"])
    assert result.exit_code == 0, result.output
    return out


def test_starters_solutions_notebooks_handout_and_kit_are_written(handout):
    assert sorted(p.name for p in handout.iterdir()) == [
        "Kb_left-finger.py", "Kj_left-finger.py", "graspgrade_kit_week3-0.1.0-py3-none-any.whl",
        "handout.html", "handout.md", "solutions", "week3.ipynb"]
    assert sorted(p.name for p in (handout / "solutions").iterdir()) == [
        "Kb_left-finger.py", "Kj_left-finger.py", "week3.ipynb"]


def test_generated_notebooks_validate_and_have_a_section_per_question(handout):
    for path in (handout / "week3.ipynb", handout / "solutions" / "week3.ipynb"):
        notebook = nbformat.read(path, as_version=4)
        nbformat.validate(notebook)
        headings = [c.source.splitlines()[0] for c in notebook.cells if c.cell_type == "markdown"]
        for qid in ("Q1", "Q2", "Q3", "Q4", "Q5"):
            assert any(h.startswith(f"## {qid} ") for h in headings), qid


def test_no_marker_and_no_solution_reaches_the_starters(handout):
    starter = (handout / "Kb_left-finger.py").read_text(encoding="utf-8")
    solution = (handout / "solutions" / "Kb_left-finger.py").read_text(encoding="utf-8")
    for text in (starter, solution):
        assert "BEGIN SOLUTION" not in text and "BEGIN STARTER" not in text
    assert "Jb_right = Jbtran" in solution and "Jb_right = Jbtran" not in starter
    assert "Q1: append the right finger" in starter and "Q1: append" not in solution
    notebook = (handout / "week3.ipynb").read_text(encoding="utf-8")
    assert "c_table = None" in notebook and "per_finger * k" not in notebook


def test_the_handout_names_every_answer(handout):
    text = (handout / "handout.md").read_text(encoding="utf-8")
    for name in ("Kbtotal", "Kbtotal_soft", "Kjtotal", "Kjtotal_rolling", "r_crit", "c_table",
                 "min_fingers"):
        assert f"`{name}`" in text
    html = (handout / "handout.html").read_text(encoding="utf-8")
    assert "<table>" in html and "<code>Kbtotal_soft</code>" in html


def test_the_starters_run_cleanly_and_answer_q1_with_the_left_finger(handout, assignment,
                                                                     tmp_path):
    from autograder.grading.pipeline import grade

    for name in ("Kb_left-finger.py", "Kj_left-finger.py"):
        shutil.copy(handout / name, tmp_path / name)
    report = grade(tmp_path, assignment)
    assert report.errors == ()
    verdicts = {q.question.id: (q.verdict, q.mistakes) for q in report.questions}
    assert verdicts["Q1"] == ("incorrect", ("one-finger",))
    assert verdicts["Q3"] == ("incorrect", ("one-finger",))


def test_without_solutions_none_are_written(tmp_path, assignment):
    generate(tmp_path, assignment)
    assert not (tmp_path / "solutions").exists()


def broken_masters(tmp_path, assignment, old, new, name="Kj_left-finger.py"):
    masters = tmp_path / "masters"
    shutil.copytree(default_masters(assignment), masters)
    text = (masters / name).read_text(encoding="utf-8")
    assert old in text
    (masters / name).write_text(text.replace(old, new), encoding="utf-8")
    return masters


def test_the_self_test_refuses_a_wrong_solution_and_writes_nothing(tmp_path, assignment):
    masters = broken_masters(tmp_path, assignment, "radius * dtheta[1], -radius * dtheta[0]",
                             "-radius * dtheta[1], radius * dtheta[0]")
    out = tmp_path / "out"
    with pytest.raises(HandoutError) as failure:
        generate(out, assignment, solutions=True, masters=masters)
    assert "the solution scripts: Q4 is incorrect" in str(failure.value)
    assert "rolling-sign" in str(failure.value)
    assert not out.exists()


def test_the_self_test_refuses_a_starter_that_already_answers_q1(tmp_path, assignment):
    masters = broken_masters(tmp_path, assignment, "# Q1: append the right finger (Jb_right, J_right) here.",
                             "fingers.append((Jbtran(w, 0, 0, 0, pi / 2, pi / 2), Matrix("
                             "[[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], "
                             "[0, 1, 1], [1, 0, 0]])))", name="Kb_left-finger.py")
    with pytest.raises(HandoutError, match="Q1 should be recognised as one-finger"):
        generate(tmp_path / "out", assignment, masters=masters)


def test_the_cli_reports_a_refused_handout_without_a_traceback(tmp_path, assignment):
    masters = broken_masters(tmp_path, assignment, "# END SOLUTION\n# BEGIN STARTER\n# Q3", "# BEGIN STARTER\n# Q3")
    result = CliRunner().invoke(main, ["handout", "--out", str(tmp_path / "o"),
                                       "--masters", str(masters)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "inside the SOLUTION block opened at line" in result.output


@pytest.mark.parametrize("text, message", [
    ("a\n# BEGIN SOLUTION\nb\n", "master.py:2: the SOLUTION block is never closed"),
    ("# END STARTER\n", "master.py:1: '# END STARTER' closes no open block"),
    ("# BEGIN SOLUTION\n# BEGIN STARTER\n", "master.py:2: '# BEGIN STARTER' inside"),
])
def test_malformed_markers_are_refused_with_their_line(text, message):
    with pytest.raises(HandoutError, match=message):
        resolve(text, "starter", "master.py")


def test_markers_keep_each_version_only():
    text = "a\n# BEGIN SOLUTION\nsolved\n# END SOLUTION\n# BEGIN STARTER\ntodo\n# END STARTER\nz\n"
    assert resolve(text, "solution", "m") == "a\nsolved\nz\n"
    assert resolve(text, "starter", "m") == "a\ntodo\nz\n"


def test_percent_cells_split_code_and_markdown():
    cells = percent_cells("import x\n# %% [markdown]\n# ## Q1 title\n# text\n# %%\ny = 1\n")
    assert cells == [("code", "import x"), ("markdown", "## Q1 title\ntext"), ("code", "y = 1")]


def test_the_masters_spec_lists_existing_files(assignment):
    spec = load_spec(default_masters(assignment))
    assert spec.scripts == ("Kb_left-finger.py", "Kj_left-finger.py")


def test_the_handout_says_how_students_install_the_kit(handout):
    text = (handout / "handout.md").read_text(encoding="utf-8")
    assert "pip install graspgrade_kit_week3-0.1.0-py3-none-any.whl" in text
    assert "graspgrade check" in text
