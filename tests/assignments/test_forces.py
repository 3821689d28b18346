"""Course-style hand-ins of a small assignment shaped like the course's week 4
(tests/fixtures/forces): the course's script edited in place with numpy, matplotlib and the
course's helper module, a number reassigned between parts, a write-up (Markdown or PDF) with
the written answer, plots, a notebook; graded with grade, check, the student kit, batch,
gradescope, handout and demo."""

import json
import re
import zipfile
from pathlib import Path

import pytest

from autograder.authoring.assignment import AssignmentError, load_assignment
from conftest import FIXTURES, graspgrade, install_kit, kit_run

FORCES = FIXTURES / "forces"
SAMPLES = FORCES / "samples"


def graded(name: str, *extra: str) -> dict:
    report = json.loads(graspgrade("grade", "--format", "json", "--assignment", FORCES,
                                   SAMPLES / name, *extra).output)
    return report


@pytest.fixture(scope="module")
def reports() -> dict:
    """Every sample's JSON report (each graded once), by sample."""
    return {path.name: graded(path.name) for path in sorted(SAMPLES.iterdir())}


def questions(report: dict) -> dict:
    return {q["id"]: q for q in report["questions"]}


def test_a_number_reassigned_for_the_next_part_answers_each_part_in_turn(reports):
    right = questions(reports["right"])
    assert right["Q1.1"]["verdict"] == right["Q1.2"]["verdict"] == "correct"
    assert "within the tolerance of 0.02" in right["Q1.1"]["feedback"]  # fint = 1.12
    # fint = 1.0 first (a known mistake of Part 1), then 1.0 again for Part 2: in turn
    reassigned = questions(reports["reassigned"])
    assert reassigned["Q1.1"]["mistakes"] == ["linear-without-x"]
    assert reassigned["Q1.1"]["score"] == 7.5 and reassigned["Q1.2"]["verdict"] == "correct"


def test_two_numbers_of_a_hand_in_are_not_taken_for_guesses_at_one_answer(reports):
    for name in ("right", "reassigned", "notebook"):
        for q in reports[name]["questions"]:
            assert "variants of it" not in q["feedback"], (name, q["id"], q["feedback"])


def test_the_courses_packages_and_helper_module_are_there_and_nothing_else(reports):
    assert reports["right"]["errors"] == []  # numpy, matplotlib and ForceUtils imported
    undeclared = reports["undeclared"]["errors"]
    assert [e["kind"] for e in undeclared] == ["forbidden"]
    assert "import pandas" in undeclared[0]["message"]
    assert "sympy, matplotlib, numpy and the files beside it" in undeclared[0]["message"]
    # it costs the questions of its own file: the written answer is still read elsewhere
    assert "the course's own file" not in " ".join(reports["undeclared"]["notices"])


def test_a_crash_before_a_parts_code_is_that_parts_error_not_a_missing_name(reports):
    crash = questions(reports["crash"])
    assert crash["Q1.1"]["verdict"] == "correct"  # assigned before the crash
    assert crash["Q1.2"]["verdict"] == crash["Q2"]["verdict"] == "error"
    assert "Forces.py, line 7: exception: NameError: name 'mu' is not defined" in \
        crash["Q1.2"]["feedback"]
    assert crash["Q1.3"]["verdict"] == "missing"  # prose: no crash stood in its way


def test_written_answers_are_found_wherever_the_course_writes_them(reports):
    found = {name: questions(reports[name])["Q1.3"] for name in
             ("right", "reassigned", "notebook", "pdf", "writeup_only")}
    assert {n: q["source"]["file"] for n, q in found.items()} == {
        "right": "writeup.md", "reassigned": "Forces.py", "notebook": "forces.ipynb",
        "pdf": "writeup.pdf", "writeup_only": "writeup.md"}
    assert found["notebook"]["source"]["cell"] == 6
    for name, q in found.items():
        assert q["verdict"] == "needs-review" and q["score"] == 0
        assert q["written"] and "a person will read it" in q["feedback"], name
    assert found["pdf"]["written"].startswith("The min rule is preferable")
    assert "squeezes no harder" not in json.dumps(found)  # the rubric is the TA's ...


def test_the_rubric_is_shown_to_the_ta_only(tmp_path):
    revealed = questions(graded("right", "--reveal"))["Q1.3"]
    assert "rubric: The min rule squeezes no harder" in revealed["feedback"]
    checked = json.loads(graspgrade("check", "--format", "json", "--assignment", FORCES,
                                    SAMPLES / "right").output)
    assert "rubric" not in json.dumps(checked)


def test_a_write_up_is_read_its_code_run_and_its_prose_quoted(reports):
    writeup = questions(reports["writeup_only"])
    assert writeup["Q1.1"]["verdict"] == "correct"  # the write-up's Python block
    assert writeup["Q1.1"]["source"] == {"file": "writeup.md", "name": "fint", "cell": None}
    assert writeup["Q1.2"]["verdict"] == "needs-review"  # stated only in prose: quoted
    assert "writeup.md says “With the min rule, fint = 1.0 is enough.”" in \
        writeup["Q1.2"]["feedback"]
    # a script's answer comes first: right's write-up also states Q1.1, its script answers
    assert questions(reports["right"])["Q1.1"]["source"]["file"] == "Forces.py"


def test_a_checker_judges_a_placement_together_with_the_quality_it_claims(reports):
    assert questions(reports["right"])["Q2"]["verdict"] == "correct"
    q2 = questions(reports["reassigned"])["Q2"]  # phi = 0.9 is good, its worth is not 1.9
    assert q2["verdict"] == "incorrect"
    assert "the push is good, but it is worth 1.978, not 1.900" in q2["feedback"]


def test_a_checker_may_leave_the_decision_to_a_person(tmp_path):
    (tmp_path / "Forces.py").write_text("phi = 1.0\n", encoding="utf-8")
    q2 = questions(json.loads(graspgrade("grade", "--format", "json", "--assignment", FORCES,
                                         tmp_path).output))["Q2"]
    assert q2["verdict"] == "needs-review"
    assert "the push is good, but no quality is stated beside it" in q2["feedback"]


def test_plots_are_kept_listed_and_shown_beside_the_verdicts(tmp_path, reports):
    out = tmp_path / "right.html"
    graspgrade("grade", "--format", "html", "--out", out, "--assignment", FORCES,
               SAMPLES / "right")
    figures = tmp_path / "right.files"
    assert sorted(p.name for p in figures.iterdir()) == ["figure-1.png"]
    assert (figures / "figure-1.png").read_bytes().startswith(b"\x89PNG")
    page = out.read_text(encoding="utf-8")
    section = page[page.index('<section id="Q1.1">'):page.index('<section id="Q1.2">')]
    assert '<img src="right.files/figure-1.png"' in section  # beside Q1.1's verdict
    # and the page's own policy lets it load them (the policy once allowed no image at all,
    # and every plot showed broken): images come only from where the page is
    policy = re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', page)[1]
    directives = dict(d.strip().split(" ", 1) for d in policy.split(";") if d.strip())
    assert directives["img-src"] == "'self'"
    report = reports["right"]
    assert report["figures"] == [{"file": "Forces.py", "cell": None, "number": 1,
                                  "path": None}]
    assert questions(report)["Q1.1"]["figures"] == [1]
    notebook = reports["notebook"]["figures"]
    assert [(f["file"], f["cell"]) for f in notebook] == [("forces.ipynb", 3)]


def test_a_pdf_write_up_is_linked_from_the_written_report(tmp_path):
    out = tmp_path / "pdf.md"
    graspgrade("grade", "--format", "md", "--out", out, "--assignment", FORCES,
               SAMPLES / "pdf")
    assert (tmp_path / "pdf.files" / "writeup.pdf").read_bytes().startswith(b"%PDF")
    assert "(pdf.files/writeup.pdf)" in out.read_text(encoding="utf-8")


def test_write_ups_of_one_name_or_of_a_long_one_are_each_linked(tmp_path):
    """Copies were named as handed in: q1/writeup.pdf and q2/writeup.pdf overwrote each
    other, and a 245-character name stopped the report being written at all."""
    import shutil

    hand_in = tmp_path / "pdfs"
    shutil.copytree(SAMPLES / "pdf", hand_in)
    for where in ("q1", "q2"):
        (hand_in / where).mkdir()
        shutil.copy(hand_in / "writeup.pdf", hand_in / where / "writeup.pdf")
    (hand_in / "writeup.pdf").rename(hand_in / ("w" * 241 + ".pdf"))
    out = tmp_path / "pdfs.md"
    graspgrade("grade", "--format", "md", "--out", out, "--assignment", FORCES, hand_in)
    copies = sorted(p.name for p in (tmp_path / "pdfs.files").iterdir())
    assert copies == ["write-up-1.pdf", "write-up-2.pdf", "writeup.pdf"]
    text = out.read_text(encoding="utf-8")
    assert all(f"(pdfs.files/{name})" in text for name in copies)


def test_every_file_of_a_hand_in_is_run_read_or_named(tmp_path):
    hand_in = tmp_path / "hand_in"
    hand_in.mkdir()
    (hand_in / "Forces.py").write_text("fint = 1.12\n", encoding="utf-8")
    (hand_in / "ForceUtils.py").write_bytes((FORCES / "ForceUtils.py").read_bytes())
    (hand_in / "plot.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (hand_in / "data.csv").write_text("1,2\n", encoding="utf-8")
    (hand_in / "notes.docx").write_bytes(b"PK")
    notices = json.loads(graspgrade("grade", "--format", "json", "--assignment", FORCES,
                                    hand_in).output)["notices"]
    assert notices == [
        "ForceUtils.py: the course's own file, not graded",
        "data.csv: data the scripts may read, not graded itself",
        "notes.docx: not graded (the grader runs .py scripts and .ipynb notebooks and reads "
        ".md and .pdf write-ups)",
        "plot.png: an image, not graded (a figure a script or notebook draws is kept and "
        "shown with the report)"]


def test_the_environment_is_declared_checked_and_installed(tmp_path):
    assignment = load_assignment(FORCES / "assignment.toml")
    assert assignment.environment.requirements == ("numpy", "matplotlib")
    assert assignment.environment.files == ("ForceUtils.py",)
    for table, words in (('packages = ["http://evil.example/x"]', "no pip requirement"),
                         ('packages = "numpy"', "must be a list"),
                         ('files = ["../outside.py"]', "must be a path beside"),
                         ('files = ["Missing.py"]', "no course file 'Missing.py'")):
        folder = tmp_path / str(abs(hash(table)))
        folder.mkdir()
        (folder / "answers.py").write_bytes((FORCES / "answers.py").read_bytes())
        text = (FORCES / "assignment.toml").read_text(encoding="utf-8").replace(
            '[environment]\npackages = ["numpy", "matplotlib"]\nfiles = ["ForceUtils.py"]',
            f"[environment]\n{table}")
        (folder / "assignment.toml").write_text(text, encoding="utf-8")
        with pytest.raises(AssignmentError, match=words):
            load_assignment(folder / "assignment.toml")


def test_the_kit_gradescope_batch_and_handout_carry_the_environment(tmp_path):
    kit = graspgrade("kit", "--out", tmp_path / "kit", "--assignment", FORCES).output
    wheel = next((tmp_path / "kit").glob("*.whl"))
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        metadata = archive.read(next(n for n in names if n.endswith("METADATA"))).decode()
    assert "Requires-Dist: numpy" in metadata and "Requires-Dist: matplotlib" in metadata
    assert "assignment/forces/ForceUtils.py" in names and "pip install" in kit
    package = tmp_path / "autograder.zip"
    graspgrade("gradescope", "--package", package, "--assignment", FORCES)
    with zipfile.ZipFile(package) as archive:
        setup = archive.read("setup.sh").decode()
        assert "assignment/ForceUtils.py" in archive.namelist()
    assert "pip install -q numpy matplotlib" in setup
    handout = tmp_path / "handout"
    graspgrade("handout", "--out", handout, "--assignment", FORCES)
    assert (handout / "ForceUtils.py").is_file() and (handout / "Forces.py").is_file()
    assert "Write your answer in words under a heading that names Q1.3" in \
        (handout / "handout.md").read_text(encoding="utf-8")


def test_a_batch_of_course_style_hand_ins_grades_as_grade_does(tmp_path, reports):
    out = tmp_path / "out"
    result = graspgrade("batch", SAMPLES, "--out", out, "--assignment", FORCES)
    grades = json.loads((out / "grades.json").read_text(encoding="utf-8"))["rows"]
    for row in grades:
        assert row["total"] == reports[row["submission"]]["score"], row["submission"]
    assert (out / "reports" / "right.files" / "figure-1.png").is_file()
    assert (out / "feedback" / "right.files" / "figure-1.png").is_file()
    assert "need review" in result.stderr  # the written answers wait for a person


def test_gradescope_leaves_a_written_answer_pending(tmp_path):
    root = tmp_path / "autograder"
    (root / "submission").mkdir(parents=True)
    for file in (SAMPLES / "right").iterdir():
        (root / "submission" / file.name).write_bytes(file.read_bytes())
    graspgrade("gradescope", "--root", root, "--assignment", FORCES)
    results = json.loads((root / "results" / "results.json").read_text(encoding="utf-8"))
    q13 = next(t for t in results["tests"] if t["name"].startswith("Q1.3"))
    assert "status" not in q13 and "needs-review" in q13.get("tags", [])
    assert "Your code drew 1 figure (Forces.py); Gradescope's results hold no images" in \
        results["output"]


def test_demo_grades_the_samples_of_any_folder(tmp_path):
    mine = tmp_path / "mine"
    (mine / "only_q1").mkdir(parents=True)
    (mine / "only_q1" / "Forces.py").write_text("fint = 1.118\n", encoding="utf-8")
    text = graspgrade("demo", "--assignment", FORCES, "--samples", mine,
                      "--out", tmp_path / "out").output
    assert "only_q1" in text and (tmp_path / "out" / "only_q1.json").is_file()
    assert not (tmp_path / "out" / "right.json").exists()  # not the assignment's own


@pytest.fixture(scope="module")
def forces_kit(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("forceskit")
    graspgrade("kit", "--out", out, "--assignment", FORCES)
    return next(out.glob("*.whl"))


def test_the_kit_installed_alone_checks_course_style_hand_ins_as_check_does(forces_kit,
                                                                            tmp_path, reports):
    bindir = install_kit(forces_kit, tmp_path / "venv")
    for name in ("right", "writeup_only"):  # (check's JSON is grade's, without expected)
        kit = kit_run(bindir, "check", str(SAMPLES / name), "--format", "json")
        assert kit.returncode == 0, kit.stderr
        shown, wanted = json.loads(kit.stdout), reports[name]
        for q, w in zip(shown["questions"], wanted["questions"]):
            if q["id"] == "Q2" and w["verdict"] != "missing":  # its checker is not in the kit,
                # and its quality, within a tolerance, is hidden by default: both at hand-in
                assert q["score"] == 0 and "judged when you hand it in" in q["feedback"]
                continue
            assert (q["verdict"], q["score"], q["written"]) == \
                (w["verdict"], w["score"], w["written"]), q["id"]
