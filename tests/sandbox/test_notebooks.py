"""Notebooks run in a real kernel, section by section, and fail one cell at a time."""

import dataclasses
import json
from functools import lru_cache

import nbformat
import pytest
from click.testing import CliRunner

from autograder.authoring.assignment import Limits, load_assignment
from autograder.cli.main import main
from autograder.grading.pipeline import grade
from autograder.sandbox import ForkServer
from autograder.sandbox.notebooks import cell_sections
from conftest import CONFINED, FIXTURES, NEEDS_CONFINEMENT

NOTEBOOKS = FIXTURES / "notebooks"
QUESTIONS = {q: (q,) for q in ("Q1", "Q2", "Q3", "Q4", "Q4r", "Q5")}


LIMITS = Limits(time_s=4, memory_mb=2048, output_kb=64, notebook_s=60)


@lru_cache(maxsize=None)
def graded(name: str):
    return grade(NOTEBOOKS / name, dataclasses.replace(load_assignment(), limits=LIMITS))


def verdicts(report):
    return {q.question.id: q.verdict for q in report.questions}


def test_names_reused_across_sections_answer_their_own_section():
    report = graded("sections_reuse_names.ipynb")
    assert report.score == 110 and not report.errors  # all right, the bonus Q5 too
    q1, q2, q3, q4 = (next(q for q in report.questions if q.question.id == i)
                      for i in ("Q1", "Q2", "Q3", "Q4"))
    assert q1.source.name == q2.source.name == "Kbtotal"
    assert q1.source.cell < q2.source.cell
    assert q3.source.name == q4.source.name == "Kjtotal"


def test_a_raising_q2_cell_costs_only_q2():
    report = graded("q2_raises.ipynb")
    assert {q: v for q, v in verdicts(report).items() if v != "correct"} == {"Q2": "incorrect"}
    q2 = next(q for q in report.questions if q.question.id == "Q2")
    assert q2.errors[0].section == "Q2" and q2.errors[0].message.startswith("cell 5:")
    assert "no-tip-compliance" in q2.mistakes
    assert "site-packages" not in q2.errors[0].message and ".cache" not in q2.errors[0].message


@pytest.mark.parametrize("name, reason", [
    ("truncated.ipynb", "does not appear to be JSON"),
    ("../../adversarial/not_a_notebook.ipynb", "it is JSON, but not in the notebook format"),
])
def test_broken_notebooks_are_reported_not_crashed_on(name, reason):
    report = graded(name)
    assert [e.kind for e in report.errors] == ["invalid-notebook"]
    assert reason in report.errors[0].message and report.score == 0


def test_magics_input_and_endless_cells_fail_one_cell_at_a_time():
    report = graded("magics_input_loop.ipynb")
    kinds = {e.cell: e.kind for e in report.errors}
    assert kinds == {1: "exception", 2: "timeout"}  # %matplotlib and !pip did not fail
    assert "input() is not available" in report.errors[0].message
    assert verdicts(report)["Q4r"] == "correct"  # from the first cell
    q5 = next(q for q in report.questions if q.question.id == "Q5")
    assert q5.parts[1].verdict.status == "correct"  # min_fingers, in the cell after the loop


def test_the_executed_notebook_is_kept_with_its_outputs():
    run = graded("sections_reuse_names.ipynb").runs[0]
    executed = nbformat.reads(run.executed, as_version=4)
    assert executed.cells[3].outputs and executed.cells[3].execution_count == 2


def test_a_broken_notebook_does_not_harm_the_scripts_beside_it(tmp_path):
    (tmp_path / "work.ipynb").write_text("{ not json", encoding="utf-8")
    (tmp_path / "Kb.py").write_bytes((FIXTURES / "broken" / "good_and_bad" / "Kb.py").read_bytes())
    report = grade(tmp_path, load_assignment())
    assert verdicts(report)["Q1"] == "correct"
    assert [e.kind for e in report.errors] == ["invalid-notebook"]


def test_sections_follow_headings_and_tags():
    cells = [nbformat.v4.new_code_cell("setup"),
             nbformat.v4.new_markdown_cell("## Q1: direct stiffness"),
             nbformat.v4.new_code_cell("a"),
             nbformat.v4.new_markdown_cell("Some words, no question."),
             nbformat.v4.new_code_cell("b"),
             nbformat.v4.new_markdown_cell("### Question 2"),
             nbformat.v4.new_code_cell("c"),
             nbformat.v4.new_markdown_cell("**Q4r)** the critical radius"),
             nbformat.v4.new_code_cell("d"),
             nbformat.v4.new_code_cell("e", metadata={"tags": ["q5"]}),
             nbformat.v4.new_markdown_cell("## Q9 (not a question of this assignment)"),
             nbformat.v4.new_code_cell("f")]
    # a heading of a question the assignment lacks ends the section before it
    assert cell_sections(cells, QUESTIONS) == [None, "Q1", "Q1", "Q1", "Q1", "Q2", "Q2",
                                               "Q4r", "Q4r", "Q5", None, None]


def test_grade_can_write_the_executed_notebook(tmp_path):
    result = CliRunner().invoke(main, ["grade", str(NOTEBOOKS / "sections_reuse_names.ipynb"),
                                       "--format", "json", "--executed", str(tmp_path)])
    assert result.exit_code == 0, result.output
    written = tmp_path / "sections_reuse_names" / "sections_reuse_names.ipynb"
    assert nbformat.read(written, as_version=4).cells[3].outputs
    report = json.loads(result.stdout)
    assert report["questions"][0]["source"]["cell"] == 4  # counted from 1, as shown


def test_sections_are_named_by_the_assignments_own_question_ids():
    cells = [nbformat.v4.new_markdown_cell("## M: the wrench map"),
             nbformat.v4.new_code_cell("a"),
             nbformat.v4.new_markdown_cell("### Exercise 1"),
             nbformat.v4.new_code_cell("b"),
             nbformat.v4.new_markdown_cell("**ex** the extra one"),
             nbformat.v4.new_code_cell("c"),
             nbformat.v4.new_markdown_cell("## Mass (a word that starts like M)"),
             nbformat.v4.new_code_cell("d"),
             nbformat.v4.new_markdown_cell("e01, again"),
             nbformat.v4.new_code_cell("e")]
    assert cell_sections(cells, {"M": ("M",), "E1": ("E1",), "Ex": ("Ex",)}) == ["M", "M", "E1", "E1", "Ex", "Ex",
                                                       "Ex", "Ex", "E1", "E1"]


# ------------------------------------------------------------------ the batch's kernel server

@pytest.fixture(scope="module")
def kernel_server():
    with ForkServer(LIMITS.packages, kernels=True) as server:
        yield server


def _outcome(report):
    return (report.score, verdicts(report),
            [(e.kind, e.cell, e.message) for e in report.errors],
            [(v.name, v.cell, v.section) for run in report.runs for v in run.values])


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)  # (portable: no server)
@pytest.mark.parametrize("name", [
    "sections_reuse_names.ipynb", "q2_raises.ipynb", "magics_input_loop.ipynb",
    "../../adversarial/huge_cell_output.ipynb",
    "../../adversarial/fills_the_kernel_channel.ipynb"])  # (daemons: test_hostile_submissions)
def test_forked_kernels_judge_and_fail_exactly_like_fresh_ones(name, kernel_server):
    forked = grade(NOTEBOOKS / name, dataclasses.replace(load_assignment(), limits=LIMITS),
                   kernel_server=kernel_server.live_address())
    assert _outcome(forked) == _outcome(graded(name))
    assert forked.runs[0].executed == graded(name).runs[0].executed


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_a_kernel_server_that_is_gone_leaves_its_notebooks_to_fresh_kernels():
    with ForkServer(LIMITS.packages, kernels=True) as server:
        address = server.live_address()
    report = grade(NOTEBOOKS / "sections_reuse_names.ipynb",
                   dataclasses.replace(load_assignment(), limits=LIMITS), kernel_server=address)
    assert _outcome(report) == _outcome(graded("sections_reuse_names.ipynb"))
