"""`graspgrade handout` builds starters and solutions from masters, and tests them first."""

import shutil

import nbformat
import pytest
from click.testing import CliRunner

from autograder.authoring import handout as handouts
from autograder.authoring.handout import generate
from autograder.authoring.masters import (HandoutError, default_masters, load_spec,
                                          percent_cells, resolve)
from autograder.cli.main import main


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """``handout --out week3 --solutions``: the folder for students, and what it printed."""
    out = tmp_path_factory.mktemp("handout") / "week3"
    result = CliRunner().invoke(main, ["handout", "--out", str(out), "--solutions"])
    assert result.exit_code == 0, result.output
    return out, result.output


@pytest.fixture(scope="module")
def handout(built):
    return built[0]


@pytest.fixture(scope="module")
def solutions(handout):
    return handout.parent / "week3-solutions"


def test_starters_solutions_notebooks_handout_and_kit_are_written(handout, solutions):
    assert sorted(p.name for p in handout.iterdir()) == [
        "Kb_left-finger.py", "Kj_left-finger.py", "graspgrade_kit_week3-0.1.0-py3-none-any.whl",
        "handout.html", "handout.md", "week3.ipynb"]
    assert sorted(p.name for p in solutions.iterdir()) == [
        "Kb_left-finger.py", "Kj_left-finger.py", "week3.ipynb"]


def test_the_solutions_go_beside_the_students_folder_and_the_output_says_where(built):
    out, printed = built
    assert sorted(p.name for p in out.parent.iterdir()) == ["week3", "week3-solutions"]
    assert not any("BEGIN SOLUTION" in p.read_text(encoding="utf-8") or "Jb_right = Jbtran"
                   in p.read_text(encoding="utf-8") for p in out.rglob("*.py"))
    assert f"for students: {out} (hand it out as it is)" in printed
    assert f"solutions, for staff only: {out.parent / 'week3-solutions'}" in printed


@pytest.fixture
def self_test_passed(monkeypatch):
    """For the tests of where files go: the self-test (the ``built`` fixture's run and the
    refusals below test it) taken as passed, not run again."""
    monkeypatch.setattr(handouts, "self_test", lambda built, spec, assignment: [])


def test_solutions_go_into_the_folder_named(tmp_path, assignment, self_test_passed):
    written = generate(tmp_path / "out", assignment, solutions=tmp_path / "staff" / "key")
    assert tmp_path / "staff" / "key" / "week3.ipynb" in written
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "Kb_left-finger.py", "Kj_left-finger.py", "graspgrade_kit_week3-0.1.0-py3-none-any.whl",
        "handout.html", "handout.md", "week3.ipynb"]


@pytest.mark.parametrize("out, solutions, complaint", [
    ("week3", "week3/solutions", "is inside week3, the folder for students"),
    ("week3", "week3", "is inside week3, the folder for students"),
    ("week3", "week3/../week3/key", "is inside week3, the folder for students"),
    ("staff/week3", "staff", "is inside the solutions folder staff"),
])
def test_solutions_inside_the_students_folder_or_around_it_are_refused(
        tmp_path, monkeypatch, out, solutions, complaint):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["handout", "--out", out, "--solutions", solutions])
    assert result.exit_code == 1 and complaint in result.output, result.output
    assert "Traceback" not in result.output and list(tmp_path.iterdir()) == []


def test_a_solutions_folder_linked_into_the_students_folder_is_refused(tmp_path, assignment):
    (tmp_path / "week3" / "private").mkdir(parents=True)
    (tmp_path / "week3-solutions").symlink_to(tmp_path / "week3" / "private")
    with pytest.raises(HandoutError, match="is inside .*week3, the folder for students"):
        generate(tmp_path / "week3", assignment, solutions=tmp_path / "week3-solutions")
    assert list((tmp_path / "week3" / "private").iterdir()) == []


def test_solutions_an_older_graspgrade_wrote_inside_the_students_folder_are_refused(
        tmp_path, assignment):
    (tmp_path / "week3" / "solutions").mkdir(parents=True)
    with pytest.raises(HandoutError, match="week3/solutions exists: graspgrade once wrote"):
        generate(tmp_path / "week3", assignment)
    assert [p.name for p in (tmp_path / "week3").iterdir()] == ["solutions"]


def test_generated_notebooks_validate_and_have_a_section_per_question(handout, solutions):
    for path in (handout / "week3.ipynb", solutions / "week3.ipynb"):
        notebook = nbformat.read(path, as_version=4)
        nbformat.validate(notebook)
        headings = [c.source.splitlines()[0] for c in notebook.cells if c.cell_type == "markdown"]
        for qid in ("Q1", "Q2", "Q3", "Q4", "Q5"):
            assert any(h.startswith(f"## {qid} ") for h in headings), qid


def test_no_marker_and_no_solution_reaches_the_starters(handout, solutions):
    starter = (handout / "Kb_left-finger.py").read_text(encoding="utf-8")
    solution = (solutions / "Kb_left-finger.py").read_text(encoding="utf-8")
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


def test_without_solutions_none_are_written(tmp_path, assignment, self_test_passed):
    generate(tmp_path / "week3", assignment)
    assert [p.name for p in tmp_path.iterdir()] == ["week3"]
    assert not (tmp_path / "week3" / "solutions").exists()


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
        generate(out, assignment, solutions=tmp_path / "out-solutions", masters=masters)
    assert "the solution scripts: Q4 is incorrect" in str(failure.value)
    assert "rolling-sign" in str(failure.value)
    assert not out.exists() and not (tmp_path / "out-solutions").exists()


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
