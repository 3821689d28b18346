"""The student view, wherever a student looks: `check` (text and JSON, which the student kit
reuses), Gradescope's results.json and a batch's feedback/ copies.  None of it may hold an
expected value, nor a scale factor; the TA's revealed report keeps them all."""

import dataclasses
import html
import json
import re
import shutil
from pathlib import Path

import pytest
import sympy as sp
from click.testing import CliRunner

from autograder.authoring.assignment import AssignmentError, load_assignment
from autograder.cli.main import main
from autograder.course.gradescope import results_json
from autograder.grading.pipeline import grade
from autograder.judging.kinds import BUILTIN
from autograder.report.mathml import mathml as as_mathml
from autograder.report.render import render_report, self_check_report
from conftest import FIXTURES, SAMPLES

SHORTEST = 5
"""Expected entries shorter than this ("0", "1", "w", "2*ka") say nothing by themselves."""
FACTOR = re.compile(r"\bfactor\b", re.IGNORECASE)


def _entries(value):
    if isinstance(value, sp.MatrixBase):
        yield from value
    elif isinstance(value, (list, tuple)):
        for item in value:
            yield from _entries(item)
    elif value is not None and not isinstance(value, str):
        yield value


_FORMS: dict[tuple[type, str], frozenset[str]] = {}


def _forms(value) -> frozenset[str]:
    """``value`` as the reports print it: text (sstr), LaTeX and MathML (without the
    <math> element around it).  Remembered by the value's exact structure (its srepr,
    which tells Float precisions apart): a hand-in's entries repeat, and printing each
    again was most of the time of the scan below."""
    key = (type(value), sp.srepr(value))
    if key not in _FORMS:
        _FORMS[key] = _printed_forms(value)
    return _FORMS[key]


def _printed_forms(value) -> frozenset[str]:
    mathml = str(as_mathml(value))
    body = mathml[mathml.index(">") + 1:mathml.rindex("</math>")]
    return frozenset({sp.sstr(value), sp.latex(value), body})


def _own_text(report, path: Path) -> str:
    """Everything the student has: their files, what they printed, every value they left,
    and their entries as the report read them (the entries where they differ)."""
    sources = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    texts = [p.read_text(encoding="utf-8", errors="replace") for p in sources]
    texts += [run.output for run in report.runs]
    values = [v.value for run in report.runs for v in run.values]
    for q in report.questions:
        for p in q.parts:
            values += [d.got for d in p.verdict.diff]
            if p.trace and p.trace.first_wrong:
                values += list(p.trace.first_wrong.check.got)
    whole = [f for v in values if isinstance(v, (sp.Basic, sp.MatrixBase)) for f in _forms(v)]
    entries = [f for v in values for e in _entries(v) for f in _forms(e)]
    return "\n".join(texts + whole + entries + [str(v) for v in values])


def _forbidden(report, own: str) -> dict[str, set[str]]:
    """Per question, the printed forms of the reference's entries (its answers and the
    steps a report names) that the student does not have in any form: a leak if shown."""
    found = {}
    for q in report.questions:
        values = list(_entries([p.expected for p in q.parts]))
        for p in q.parts:
            trace = p.trace
            steps = ([trace.first_wrong] if trace and trace.first_wrong else []) + \
                list(trace.harmless if trace else ())
            values += [e for s in steps for e in s.check.expected]
        found[q.question.id] = {
            form for v in values if len(sp.sstr(v).replace(" ", "")) >= SHORTEST
            for form in _forms(v) if len(form) >= SHORTEST and form not in own}
    return found


def _strings(data) -> str:
    if isinstance(data, dict):
        return "\n".join(_strings(v) for v in [*data, *data.values()])
    if isinstance(data, list):
        return "\n".join(map(_strings, data))
    return str(data)


def _readings(text: str) -> list[str]:
    """A page as it is, with HTML entities undone, and with Markdown's backslashes undone."""
    plain = html.unescape(text)
    return [text, plain, re.sub(r"\\(.)", r"\1", plain)]


def _shown(forms: set[str], text: str) -> set[str]:
    readings = _readings(text)
    return {f for f in forms if any(f in r for r in readings)}


@pytest.fixture(scope="module")
def graded(corpus):
    """Each submission graded once, revealed; every view is derived from that report."""
    return {name: (path, assignment, full) for name, (path, assignment, full, _) in
            corpus.items()}


def _student_texts(report, assignment) -> dict[str, str]:
    view = report.student_view()
    return {"check text": self_check_report(report, "text"),
            "check json": _strings(json.loads(self_check_report(report, "json"))),
            "results.json": _strings(results_json(report, assignment)),
            "feedback md": render_report(view, "md"),
            "feedback html": render_report(view, "html")}


def _staff_text(report) -> str:
    return "\n".join(render_report(report, fmt) for fmt in ("text", "md", "html", "json"))


def test_no_student_view_holds_an_expected_value_which_the_revealed_report_shows(corpus):
    """check (text and JSON, with the full graspgrade and with the kit), results.json and
    the feedback copies, for every fixture and sample."""
    questions_checked = 0
    for name, (path, assignment, report, kit) in corpus.items():
        forbidden = _forbidden(report, _own_text(report, path))
        staff = _staff_text(report)
        for q in report.questions:  # the scan finds them where they are shown
            if q.verdict != "correct" and forbidden[q.question.id]:
                assert _shown(forbidden[q.question.id], staff), (name, q.question.id)
                questions_checked += 1
        every = set().union(*forbidden.values())
        texts = {**_student_texts(report, assignment),
                 "kit check text": self_check_report(kit, "text"),
                 "kit check json": _strings(json.loads(self_check_report(kit, "json")))}
        for where, text in texts.items():
            assert not _shown(every, text), (name, where, sorted(_shown(every, text))[:3])
            assert not FACTOR.search(text), (name, where)
    assert questions_checked >= 100  # the scan is not vacuous


def test_the_factor_of_a_scaled_answer_is_only_in_the_revealed_report(graded):
    _, assignment, report = graded["week3/scaled"]
    assert "the factor is" in _staff_text(report)
    assert not any(FACTOR.search(t) for t in _student_texts(report, assignment).values())


def test_a_batch_hands_back_feedback_without_expected_values(graded, tmp_path):
    folder = tmp_path / "class"
    picked = ["week3/scaled", "week3/jq2_sign_slip", "week3/structural.py"]
    for name in picked:
        path = graded[name][0]
        target = folder / path.name
        if path.is_dir():
            shutil.copytree(path, target)
        else:
            target.parent.mkdir(exist_ok=True)
            target.write_bytes(path.read_bytes())
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(folder), "--out", str(out), "--jobs", "2"])
    assert result.exit_code == 0, result.output
    for name in picked:
        path, _, report = graded[name]
        every = set().union(*_forbidden(report, _own_text(report, path)).values())
        assert every
        for suffix in ("md", "html"):
            staff = (out / "reports" / f"{Path(name).stem}.{suffix}").read_text(encoding="utf-8")
            student = (out / "feedback" / f"{Path(name).stem}.{suffix}").read_text(
                encoding="utf-8")
            assert _shown(every, staff)
            assert not _shown(every, student) and not FACTOR.search(student), (name, suffix)


def _without_expected(data):
    if isinstance(data, dict):
        return {k: _without_expected(v) for k, v in data.items() if k != "expected"}
    if isinstance(data, list):
        return [_without_expected(v) for v in data]
    return data


@pytest.mark.parametrize("fixture", ["course/jq2_sign_slip", "broken/syntax_error.py"])
def test_check_json_is_grade_json_without_any_expected_key(fixture, revealed):
    path = str(FIXTURES / fixture)
    checked = CliRunner().invoke(main, ["check", path, "--format", "json"])
    graded_json = CliRunner().invoke(main, ["grade", path, "--format", "json"])
    assert checked.exit_code == graded_json.exit_code == 0, checked.output
    again = self_check_report(revealed(Path(fixture).name), "json")  # (graded apart)
    assert checked.output == again  # deterministic: scripts compare it
    student = json.loads(checked.output)
    assert '"expected"' not in checked.output
    assert student == _without_expected(json.loads(graded_json.output))
    if fixture.startswith("course"):
        step = next(q["first_wrong_step"] for q in student["questions"]
                    if q["first_wrong_step"])
        assert step["got"] and "expected" not in step
    else:
        assert student["errors"][0]["line"] == 3


def test_a_syntax_error_gives_its_line_and_message_everywhere(graded):
    _, assignment, report = graded["week3/syntax_error.py"]
    said = "syntax_error.py, line 3: syntax: '(' was never closed"
    texts = _student_texts(report, assignment)
    for where in ("check text", "check json", "results.json", "feedback md", "feedback html"):
        assert said in html.unescape(texts[where]).replace("\\", ""), where
    results = results_json(report, assignment)
    assert said in results["output"] and said in results["tests"][0]["output"]
    assert "Kbtotal = sp.Matrix([[1, 2], [3, 4]]" in results["tests"][0]["output"]


def test_a_notebook_syntax_error_names_its_cell_and_line(tmp_path):
    notebook = {"cells": [{"cell_type": "code", "id": "a", "metadata": {},
                           "execution_count": None, "outputs": [], "source": "x = (1,\n"}],
                "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    path = tmp_path / "syn.ipynb"
    path.write_text(json.dumps(notebook), encoding="utf-8")
    shown = self_check_report(grade(path, load_assignment()), "text")
    assert "syn.ipynb, cell 1, line 1: syntax: " in shown and "    x = (1," in shown


def test_gradescope_shows_each_question_as_check_does(graded):
    _, assignment, report = graded["week3/jq2_sign_slip"]
    text = self_check_report(report, "text")
    for test in results_json(report, assignment)["tests"]:
        for line in test["output"].splitlines():
            assert line in text, line
    q1 = results_json(report, assignment)["tests"][0]["output"]
    assert "found: " in q1 and " got " in q1 and "The first wrong step is your" in q1


def test_a_needs_review_question_is_pending_for_the_student_and_routed_to_staff(graded):
    _, assignment, report = graded["week3/radius_printed"]
    results = results_json(report, assignment)
    shown = [t for t in results["tests"] if t["name"].startswith("Q4r")]
    student, staff = shown
    assert "status" not in student and student["score"] == 0
    assert student["output"].startswith("Pending: a person will grade this question")
    assert student["tags"] == ["needs-review"] and student["visibility"] == "visible"
    assert staff["visibility"] == "hidden" and staff["max_score"] == 0
    assert "prints “critical radius" in staff["output"]
    assert results["extra_data"] == {"needs_review": ["Q4r"]}
    everything = json.dumps(results)
    assert "failed" not in json.dumps(student) and "has been told" not in everything
    full = results_json(report, dataclasses.replace(assignment, needs_review_points="full"))
    assert next(t for t in full["tests"] if t["name"].startswith("Q4r"))["score"] == 10
    assert full["score"] == results["score"] + 10


@pytest.mark.parametrize("value", ['"half"', "0", "true", '["zero"]'])
def test_needs_review_points_is_validated(tmp_path, value):
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    text = text.replace('needs_review_points = "zero"', f"needs_review_points = {value}")
    with pytest.raises(AssignmentError, match=r"needs_review_points must be 'zero' or 'full'"):
        load_assignment(_beside_week3(tmp_path, text))


def _beside_week3(tmp_path: Path, text: str) -> Path:
    """The week-3 toml, edited, in a copy of its folder (its reference modules resolve)."""
    folder = tmp_path / "week3"
    shutil.copytree(SAMPLES.parent, folder, ignore=shutil.ignore_patterns("samples"))
    (folder / "assignment.toml").write_text(text, encoding="utf-8")
    return folder / "assignment.toml"


@pytest.mark.parametrize("kind", sorted(BUILTIN))
def test_a_mistake_sentence_names_the_answer_by_its_kind(kind):
    assignment = load_assignment()
    sentence = assignment.sentence("scaled", BUILTIN[kind].noun)
    assert sentence.startswith(f"Your {BUILTIN[kind].noun} ")
    if kind != "matrix":
        assert "matrix" not in sentence


def test_a_scaled_critical_radius_is_called_an_expression(graded, tmp_path):
    script = tmp_path / "q4r.py"
    script.write_text('import sympy as sp\nw = sp.Symbol("w")\nr_crit = 3*w\n', encoding="utf-8")
    report = grade(script, load_assignment(), reveal=True)
    shown = self_check_report(report, "text")
    assert "[scaled] Your expression is a constant multiple of the right answer." in shown
    assert "matrix" not in shown.split(" Q4r ")[1].split(" Q5 ")[0]
    assert "the factor is 3" in render_report(report, "text")


def test_a_bad_placeholder_in_a_mistake_sentence_is_refused(tmp_path):
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    text = text.replace("Your {noun} is the transpose", "Your {nuon} is the transpose")
    with pytest.raises(AssignmentError, match=r"\[mistakes.transposed\]: bad placeholder"):
        load_assignment(_beside_week3(tmp_path, text))
