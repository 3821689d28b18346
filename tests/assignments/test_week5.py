"""Week 5 (rolling contact) as the course hands it out, through every command: its derivation
and rolling scripts edited in place, write-ups (Markdown, a notebook), plots, the ω of the
rolling script read from its three numbers."""

import json
import re
import shutil
import zipfile

import pytest

from assignment import bundled
from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from conftest import gradebook_rows, graspgrade, install_kit, kit_run

WEEK5 = bundled()["week5"]
SAMPLES = WEEK5.parent / "samples"
HANDOUT = WEEK5.parent / "handout"


@pytest.fixture(scope="module")
def week5():
    return load_assignment(WEEK5)


@pytest.fixture(scope="module")
def reports(corpus):
    """Every sample's report (revealed), from the corpus the session grades once."""
    return {path.stem: full for path, assignment, full, _ in corpus.values()
            if assignment.id == "week5"}


def found(report):
    return {q.question.id: q for q in report.questions}


def test_a_right_course_hand_in_gets_every_scored_point_and_a_person_reads_the_rest(reports):
    ana = found(reports["ana"])
    assert ana["Q1"].verdict == ana["Q2.2"].verdict == "correct"
    assert ana["Q2.1"].verdict == ana["Q2.3"].verdict == "needs-review"
    assert reports["ana"].score == 65  # Q1 and Q2.2; Q2.1 and Q2.3 wait for a person
    omega = ana["Q2.2"].parts[0].answer
    assert omega.source.name == "omegax_t, omegay_t, omegaz_t"   # the script's own numbers
    # those under the heading of Q2.2, not Q2.1's line drawn again under Q2.3's
    assert [float(x) for x in omega.value] == pytest.approx([0, 0.1, 0.1])
    assert "straight line" in ana["Q2.1"].parts[0].answer.value  # the write-up's text
    assert len(reports["ana"].figures) == 2
    assert (ana["Q2.2"].figures, ana["Q2.3"].figures) == ((0,), (1,))
    assert ana["Q2.1"].figures == ()   # its heading has no code: nothing was drawn under it


@pytest.mark.parametrize("explored, verdict", [
    ("omegax_t = 0.05\nomegay_t = 0.1\nomegaz_t = 0.1\n", "needs-review"),  # no circle
    ("omegax_t = 0.0\nomegay_t = 0.2\nomegaz_t = 0.1\n", "correct"),   # a circle too
    ("omegaz_t = 0.2\n", "correct"),   # ωz alone set again: the column of the latest three
])
def test_an_exploration_after_the_answer_under_its_own_heading_goes_to_a_person(
        explored, verdict, week5, tmp_path):
    """ω set for Q2.2, then tried again in a cell of its own under the same heading (the
    trial's w5_g_mia): its last value is graded; when that draws no circle and the first
    did, a person decides which the student meant."""
    text = (SAMPLES / "ana" / "rolling_sphere.py").read_text(encoding="utf-8")
    q22, q23 = text.split("# %% [markdown]\n# ## Q2.3", 1)
    shutil.copy(SAMPLES / "ana" / "sphere_derivation.py", tmp_path)
    (tmp_path / "rolling_sphere.py").write_text(
        f"{q22}# %%\n# what if ω changes a little? (exploring)\n{explored}\n"
        f"# %% [markdown]\n# ## Q2.3{q23}", encoding="utf-8")
    q = found(grade(tmp_path, week5))["Q2.2"]
    omega = q.parts[0]
    assert omega.verdict.status == verdict
    said = "the last value of omegax_t, omegay_t, omegaz_t under the heading of Q2.2 is " \
           "graded, and an earlier value there is right: a person decides"
    assert (said in " ".join(omega.verdict.notes)) == (verdict == "needs-review")


def test_a_loop_over_omega_is_checked_at_its_last_few_values_only(week5, tmp_path):
    """400 ω set in a loop under Q2.2's heading, each a circle: each column of the three
    numbers costs a check of its own (a simulated roll), so a section offers its last few
    (the run reports some 200 values of the names: 68 columns), the answer the last."""
    import sympy as sp

    from autograder.grading.bind import COLUMNS, assembled
    from autograder.sandbox import Capture, FileRun, Value

    (tmp_path / "rolling_sphere.py").write_text(
        "# Q2.2: circles\nfor k in range(400):\n    omegax_t = 0.0\n    omegay_t = 0.1\n"
        "    omegaz_t = 0.1 + k / 1000\n", encoding="utf-8")
    q = found(grade(tmp_path, week5))["Q2.2"]
    assert q.parts[0].verdict.status == "correct"
    assert [float(x) for x in q.parts[0].answer.value] == pytest.approx([0, 0.1, 0.499])
    values = tuple(Value("rolling_sphere.py", f"omega{axis}_t", sp.Float(k), section="Q2.2")
                   for k in range(400) for axis in "xyz")
    made = [v for v in assembled(Capture("s", (FileRun("rolling_sphere.py", values, (), "", 0,
                                                        0.0),), ()), week5).values
            if v.name == "omegax_t, omegay_t, omegaz_t"]
    assert len(made) == COLUMNS < 400 and [float(x) for x in made[-1].value] == [399] * 3


def test_k_is_checked_not_scored_and_its_inward_normal_is_named_at_its_step(reports):
    q1 = found(reports["ben_inward_normal"])["Q1"]
    k = next(p for p in q1.parts if p.part.name == "K")
    assert (q1.verdict, q1.score) == ("correct", 35)      # a wrong K costs nothing
    assert k.verdict.status == "incorrect" and k.verdict.mistakes == ("inward-normal",)
    assert k.trace.first_wrong.step.key == "zu"


def test_a_torsion_written_as_a_column_is_named_transposed(week5):
    # T is a row, [0, -tan(u)/R] as Montana prints it; a column of it is its transpose
    import sympy as sp

    from autograder.authoring.catalogue import load_catalogue
    from conftest import judge_value

    R, u = sp.symbols("R u")   # as the sandbox sends them back: by name
    q1 = week5.question("Q1")
    torsion = next(p for p in q1.parts if p.name == "T")
    expected = load_catalogue(week5)
    column = judge_value(sp.Matrix([0, -sp.tan(u) / R]), q1, torsion, week5, expected)
    assert column.mistakes == ("transposed",) and column.status == "incorrect"
    assert column.shape_problem == "expected a 1x2 matrix, found a 2x1 matrix"
    other = judge_value(sp.Matrix([0, sp.tan(u) / R]), q1, torsion, week5, expected)
    assert other.mistakes == () and other.shape_problem


def test_an_equator_circle_is_a_circle_too(reports):
    assert found(reports["ben_inward_normal"])["Q2.2"].verdict == "correct"  # ω = (0.1, 0, 0.1)
    assert found(reports["ben_inward_normal"])["Q2.3"].verdict == "missing"


def test_a_wrong_t_names_its_first_wrong_step(reports):
    dan = found(reports["dan_old_script"])
    t = next(p for p in dan["Q1"].parts if p.part.name == "T")
    assert t.verdict.status == "incorrect" and t.trace.first_wrong.step.key == "xuu"
    assert t.trace.first_wrong.value.file == "sphere_derivation.py"


def test_a_wrong_length_is_named_as_one_expression_not_as_an_entry(week5, tmp_path):
    # ‖c_v‖ taken as R (cos u forgotten): the step is one expression, with no entry (1,1)
    text = (SAMPLES / "ana" / "sphere_derivation.py").read_text(encoding="utf-8")
    assert "normpvpos = refine(normpv, Q.positive(cos(u)))" in text
    (tmp_path / "sphere_derivation.py").write_text(text.replace(
        "normpvpos = refine(normpv, Q.positive(cos(u)))", "normpvpos = R"), encoding="utf-8")
    q1 = json.loads(graspgrade("grade", "--assignment", "week5", "--format", "json",
                               tmp_path).output)["questions"][0]
    assert "The first wrong step is your normpvpos (the length ‖c_v‖ of partialv, with " \
        "cos u > 0) in sphere_derivation.py: it differs (yours: R)." in q1["feedback"]
    assert "entry (1,1) differs" not in q1["feedback"]


def test_a_torsion_transposed_in_a_script_is_named_so_and_nothing_else(tmp_path):
    # T = (yu.T * Tb).T: every step is right, and the shape says what broke; "Your Tb is
    # right; T does not follow from it" beside it read as a second, unexplained mistake
    text = (SAMPLES / "ana" / "sphere_derivation.py").read_text(encoding="utf-8")
    (tmp_path / "sphere_derivation.py").write_text(text.replace(
        "T = simplify(yu.T * Tb)", "T = simplify(yu.T * Tb).T"), encoding="utf-8")
    q1 = json.loads(graspgrade("grade", "--assignment", "week5", "--format", "json",
                               tmp_path).output)["questions"][0]
    assert "transposed" in q1["mistakes"]
    assert "does not follow" not in q1["feedback"]


def test_the_old_script_runs_and_a_diameter_stated_in_prose_goes_to_a_person(reports):
    dan = found(reports["dan_old_script"])
    omega, diameter = dan["Q2.2"].parts
    assert omega.verdict.status == "correct"                   # (0, 1, 2), through the poles
    assert diameter.verdict.status == "needs-review"
    assert "its diameter is about 1" in " ".join(diameter.verdict.notes)
    assert not reports["dan_old_script"].errors


def test_the_sheets_misprint_q3_3_answers_q2_3(reports):
    q23 = found(reports["dan_old_script"])["Q2.3"]
    assert q23.verdict == "needs-review" and "tan(u2)" in q23.parts[0].answer.value


def test_a_notebook_with_the_missing_cos_a_flipped_t_and_a_straight_line(reports):
    chloe = found(reports["chloe"])
    m, t, _ = chloe["Q1"].parts
    assert m.verdict.mistakes == ("metric-without-cos",)
    assert t.verdict.mistakes == ("sign-flipped",)
    assert chloe["Q2.2"].verdict == "incorrect"
    assert "straight line" in chloe["Q2.2"].feedback
    assert "## Q2.2" not in chloe["Q2.1"].parts[0].answer.value  # each heading its own text


@pytest.mark.parametrize("tmat1", ["Matrix([[0, -tan(u1)]])", "Matrix([[0, tan(u2)]])"])
def test_both_versions_of_the_course_rolling_script_run_as_handed_in(week5, tmp_path, tmat1):
    script = (SAMPLES / "ana" / "rolling_sphere.py").read_text(encoding="utf-8")
    assert "Tmat1 = Matrix([[0, -tan(u1)]])" in script
    (tmp_path / "rolling_sphere.py").write_text(script.replace(
        "Matrix([[0, -tan(u1)]])", tmat1), encoding="utf-8")
    report = grade(tmp_path, week5)
    assert not report.errors and found(report)["Q2.2"].verdict == "correct"
    assert len(report.figures) == 2   # the circle, and Q2.1's line drawn beside it for Q2.3


def test_demo_grades_week5_samples_and_its_starters(tmp_path):
    # one sample (the corpus grades every one; demo's own folder of samples is week 3's
    # test), and the course's unmodified starters
    samples = tmp_path / "samples"
    shutil.copytree(SAMPLES / "ana", samples / "ana")
    result = graspgrade("demo", "--assignment", "week5", "--samples", samples,
                        "--out", tmp_path / "out")
    assert "Week 5: rolling contact" in result.output
    lines = {line.split()[0]: line for line in result.output.splitlines() if line.strip()}
    assert re.search(r"\b65\s*/\s*100\b", lines["ana"])
    assert "unmodified_starters" in lines
    assert (tmp_path / "out" / "ana.html").is_file() and (tmp_path / "out" / "ana.files").is_dir()


def test_handout_builds_the_course_scripts_and_its_solutions(tmp_path):
    # written only once its self-test graded these solutions (tests/authoring/test_handout.py
    # shows a wrong one refused), as scripts and as a notebook
    out = tmp_path / "handout"
    result = graspgrade("handout", "--assignment", "week5", "--out", out, "--solutions")
    assert "rolling_sphere.py" in result.output and "sphere_derivation.py" in result.output
    handout = (out / "handout.md").read_text(encoding="utf-8")
    assert "Montana" in handout and "Cutkosky" not in handout
    starter = (out / "rolling_sphere.py").read_text(encoding="utf-8")
    assert "BEGIN SOLUTION" not in starter and "omegax_t = 0.1" in starter
    assert (tmp_path / "handout-solutions" / "week5.ipynb").is_file()


def test_batch_grades_a_week5_class(tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    # two of the samples (the corpus grades every one)
    shutil.copytree(SAMPLES / "ana", folder / "ana")
    shutil.copy(SAMPLES / "chloe.ipynb", folder)
    graspgrade("batch", folder, "--out", tmp_path / "out", "--assignment", "week5")
    rows = gradebook_rows(tmp_path / "out")
    assert float(rows["ana"]["total"]) == 65 and rows["ana"]["status"] == "needs-review"
    assert rows["chloe"]["Q2.2 verdict"] == "incorrect"


def test_gradescope_carries_the_assignment_and_leaves_written_answers_pending(tmp_path):
    package = tmp_path / "autograder.zip"
    graspgrade("gradescope", "--package", package, "--assignment", "week5")
    with zipfile.ZipFile(package) as zf:
        names = set(zf.namelist())
        assert {"assignment/assignment.toml", "assignment/handout/handout.toml"} <= names
        assert not any(n.startswith("assignment/samples") for n in names)
        assert "pip install" in zf.read("setup.sh").decode() and "numpy" in \
            zf.read("setup.sh").decode()
    root = tmp_path / "root"
    shutil.copytree(SAMPLES / "ana", root / "submission")
    graspgrade("gradescope", "--root", root, "--assignment", "week5")
    results = json.loads((root / "results" / "results.json").read_text(encoding="utf-8"))
    visible = [t for t in results["tests"] if t["visibility"] == "visible"]
    assert [t["name"].split(":")[0] for t in visible] == ["Q1", "Q2.1", "Q2.2", "Q2.3"]
    assert results["score"] == 65 and "(pending)" in visible[1]["name"]


def test_the_kit_installed_alone_checks_the_course_hand_ins(tmp_path):
    graspgrade("kit", "--assignment", "week5", "--out", tmp_path)
    bindir = install_kit(next(tmp_path.glob("*.whl")), tmp_path / "venv")
    kit = kit_run(bindir, "check", str(SAMPLES / "dan_old_script"), "--format", "json")
    assert kit.returncode == 0, kit.stderr
    shown = {q["id"]: q for q in json.loads(kit.stdout)["questions"]}
    assert shown["Q1"]["first_wrong_step"]["step"] == "xuu"
    assert shown["Q2.3"]["verdict"] == "needs-review"
    assert "judged when you hand it in" in shown["Q2.2"]["feedback"]   # its checker stays home
