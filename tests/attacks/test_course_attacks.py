"""Attacks on the course's side of grading: the TA's grade management (LMS downloads,
versions, late policy, review and overrides, gradebook, feedback/ and export) against
hostile names, files and hand edits.

Tests named for a behaviour the grader should have; the ones that fail on the code this
was written against are listed in the red-team report (not marked xfail on purpose).
"""

import csv
import io
import json
import shutil
import zipfile

import pytest
from click.testing import CliRunner
from markdown_it import MarkdownIt

from autograder.authoring.assignment import load_assignment
from autograder.cli.main import main
from autograder.course.downloads import discover, gradescope_metadata
from autograder.course.overrides import OverrideError, parse_overrides
from conftest import (FIXTURES, LATE_POLICY, SAMPLES, copy_of_batch, gradebook_rows,
                      graspgrade)

COURSE = FIXTURES / "course"
ADMIN = FIXTURES / "admin"
Q1_ONLY = COURSE / "q1_only" / "Kb_left-finger.py"  # Q1 right: 20 points
ONE_FINGER = FIXTURES / "mistakes" / "one_finger.py"  # Q1 wrong: 0 points


def grades(out):
    return json.loads((out / "grades.json").read_text(encoding="utf-8"))["rows"]


def gradescope_folder(folder, name, source=Q1_ONLY):
    (folder / name).mkdir()
    shutil.copy(source, folder / name / "Kb_left-finger.py")


# ----------------------------------------------------------------------------- one class

METADATA = """\
submission_1:
  :submitters:
  - :name: Gina Garbletime
    :sid: '11'
    :email: gina@uni.edu
  :created_at: 2026-10-05 12:00:00 PDT
submission_2:
  :submitters:
  - :name: |-
      Hal
      - :name: Mallory
    :sid: '22'
    :email: hal@uni.edu
  :created_at: 2026-10-01 12:00:00.000000 -07:00
submission_3:
  :submitters:
  - :name: Ivy Fourdays
    :sid: '33'
    :email: ivy@uni.edu
  :created_at: 2026-10-06 12:00:00.000000 -07:00
submission_4:
  :submitters:
  - :name: Jo Utc
    :sid: '44'
    :email: jo@uni.edu
  :created_at: 2026-10-03 06:30:00.000000 +00:00
submission_5:
  :submitters:
  - :name: Kim Group
    :sid: '55'
    :email: kim@uni.edu
  - :name: Lee Group
    :sid: '56'
    :email: lee@uni.edu
  :created_at: 2026-10-01 12:00:00.000000 -07:00
"""


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """One class, graded once against week 3 with a per-day late policy (10 a day, at most
    30): needs-review hand-ins (one printing escape codes), a Canvas zip, a Canvas file
    handed in again whose name ends in a number, a Canvas late flag (no time known), a
    scaled answer, and Gradescope uploads with odd times, a multi-line name and a group."""
    root = tmp_path_factory.mktemp("admin")
    folder = root / "downloads"
    folder.mkdir()
    shutil.copytree(COURSE / "radius_printed", folder / "pat")
    shutil.copytree(ADMIN / "radius_ansi", folder / "ansi")
    shutil.copytree(ADMIN / "scaled", folder / "scaly")
    shutil.copytree(COURSE / "jq2_sign_slip", folder / "slip")
    shutil.copy(Q1_ONLY, folder / "carl.py")
    with zipfile.ZipFile(folder / "zed_5_50_week3.zip", "w") as zf:
        for script in sorted((COURSE / "complete").glob("*.py")):
            zf.write(script, script.name)
    shutil.copy(folder / "zed_5_50_week3.zip", folder / "plainzip.zip")
    shutil.copy(ONE_FINGER, folder / "ann_2_20_hw-2.py")
    shutil.copy(Q1_ONLY, folder / "ann_2_21_hw-2-1.py")
    shutil.copy(Q1_ONLY, folder / "bob_late_3_30_Kb_left-finger.py")
    for n in range(1, 6):
        gradescope_folder(folder, f"submission_{n}")
    (folder / "submission_metadata.yml").write_text(METADATA, encoding="utf-8")
    assignment = root / "assignment.toml"
    assignment.write_text((SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
                          + LATE_POLICY, encoding="utf-8")
    out = root / "out"
    graspgrade("batch", folder, "--out", out, "--jobs", "4", "--assignment", assignment)
    return folder, out, assignment


# --- LMS downloads ---------------------------------------------------------------

def test_a_canvas_zip_hand_in_is_graded_like_the_same_zip_handed_in_directly(klass):
    _, out, _ = klass
    book = gradebook_rows(out)
    assert book["plainzip"]["total"] == "100"   # the course's Q1-Q4, right
    assert book["zed_5"]["status"] != "error", book["zed_5"]["notes"]
    assert book["zed_5"]["total"] == book["plainzip"]["total"]


def test_a_canvas_resubmission_of_a_file_named_with_a_number_grades_one_version(tmp_path):
    for name in ("ann_2_20_hw-2.py", "ann_2_21_hw-2-1.py"):
        (tmp_path / name).write_text("x = 1\n", encoding="utf-8")
    [ann] = discover(tmp_path)
    assert [p.name for p in ann.paths] == ["ann_2_21_hw-2-1.py"]
    assert ann.set_aside == ("hw-2.py",)


def test_canvas_names_that_look_like_versions_group_without_crashing(tmp_path):
    names = ["a_1_10_k-1.py", "a_1_11_k-01.py",  # the same number: the later file id wins
             "a_1_12_x-99999999999999999999.py", "a_1_13_x.py",
             "a_1_14_K.py", "a_1_15_k.py",  # differ only by case: two files
             "a_1_16_.py-1", "a_1_17_n-1"]
    for name in names:
        (tmp_path / name).write_text("x = 1\n", encoding="utf-8")
    [entry] = discover(tmp_path)
    kept = {p.name for p in entry.paths}
    assert "a_1_11_k-01.py" in kept and "a_1_10_k-1.py" not in kept
    assert "a_1_12_x-99999999999999999999.py" in kept and "a_1_13_x.py" not in kept
    assert "a_1_14_K.py" in kept


@pytest.mark.parametrize("name, login, late", [
    ("late_4_40_x.py", "late", False),  # a student whose login is "late"
    ("late_late_4_40_x.py", "late", True),
    ("doe_4_40_late_x.py", "doe", False),  # "late_" in the student's own file name
])
def test_a_late_looking_login_or_file_name_is_not_a_late_flag(tmp_path, name, login, late):
    (tmp_path / name).write_text("x = 1\n", encoding="utf-8")
    [entry] = discover(tmp_path)
    assert entry.students[0].name == login and entry.late is late


def test_a_gradescope_name_on_several_lines_gives_one_student_with_their_own_ids(klass):
    _, out, _ = klass
    mine = [r for r in grades(out) if r["submission"] == "submission_2"]
    assert len(mine) == 1, [(r["name"], r["ids"]) for r in mine]
    assert mine[0]["ids"] == {"sid": "22", "email": "hal@uni.edu"}
    assert mine[0]["name"].startswith("Hal")


def test_a_gradescope_name_cannot_add_a_submitter_who_takes_the_real_ids():
    """Ruby's YAML writes a name holding newlines as a block: its lines are the name."""
    name = "x\n- :name: Victim\n  :sid: '999'\n  :email: victim@uni.edu\n- :name: Mallory"
    block = "\n".join("      " + line for line in name.splitlines())
    uploads = gradescope_metadata(f"submission_7:\n  :submitters:\n  - :name: |-\n{block}\n"
                                  "    :sid: '77'\n    :email: mal@uni.edu\n")
    students = uploads["submission_7"].students
    assert len(students) == 1, students
    assert students[0].get("email") == "mal@uni.edu"
    assert students[0].get("sid") == "77"  # the victim's ids are only text of the name
    assert students[0]["name"].startswith("x\n- :name: Victim")


@pytest.mark.parametrize("text", [
    "submission_1:\n\t:submitters:\n\t- :name: Tab\n",
    "submission_1:\n  :submitters:\n  - :sid: 1\n",
    "submission_1:\n  :submitters:\n  -   :name: 'Odd \"quotes\"'\n      :email: \"a@b\"\n",
    "submission_1:\n  :created_at: not a date at all\n  :submitters:\n",
    "submission_1:\n  :submitters:\n  - :name: " + "N" * 100_000 + "\n",
    ": : :\n:\n-\n  - :name:\n",
])
def test_odd_gradescope_metadata_never_crashes_discovery(tmp_path, text):
    gradescope_folder(tmp_path, "submission_1")
    (tmp_path / "submission_metadata.yml").write_text(text, encoding="utf-8")
    [entry] = discover(tmp_path)
    assert entry.name == "submission_1" and entry.students


def test_a_group_submission_gives_each_member_a_row_with_their_ids(klass):
    _, out, _ = klass
    group = [r for r in grades(out) if r["submission"] == "submission_5"]
    assert [(r["name"], r["ids"]) for r in group] == [
        ("Kim Group", {"sid": "55", "email": "kim@uni.edu"}),
        ("Lee Group", {"sid": "56", "email": "lee@uni.edu"})]
    assert {r["total"] for r in group} == {20.0}


# --- late policy -----------------------------------------------------------------

def test_a_penalty_larger_than_the_score_leaves_zero_not_a_negative_total(klass):
    _, out, _ = klass
    ivy = gradebook_rows(out)["submission_3"]
    assert ivy["late"] == "yes" and ivy["penalty"] == "30" and ivy["total"] == "0"
    [row] = [r for r in grades(out) if r["submission"] == "submission_3"]
    assert (row["total"], row["raw_total"], row["penalty"]) == (0.0, 20.0, 30.0)


def test_an_upload_in_another_time_zone_before_the_due_time_is_on_time(klass):
    _, out, _ = klass
    jo = gradebook_rows(out)["submission_4"]  # 06:30 UTC on the 3rd is 23:30 on the 2nd at -07:00
    assert jo["late"] == "" and jo["total"] == "20"


def test_an_unreadable_gradescope_upload_time_is_not_taken_for_on_time(klass):
    """A per-day policy and a created_at the grader cannot read: the penalty is a person's
    call (like a Canvas late flag), not silently zero."""
    _, out, _ = klass
    gina = gradebook_rows(out)["submission_1"]  # 2026-10-05 12:00 PDT: three days late
    assert gina["late"] == "yes" or "decide by hand" in gina["notes"], gina


def test_a_late_penalty_left_to_decide_by_hand_does_not_reach_the_lms_as_full_credit(klass):
    _, out, _ = klass
    assert "late penalty to decide by hand" in gradebook_rows(out)["bob_3"]["notes"]
    result = graspgrade("export", out, "--to", "canvas", "--column", "Week 3 (1)")
    exported = {r["ID"]: r for r in csv.DictReader(io.StringIO(result.stdout))}
    assert "3" not in exported or "bob_3" in result.stderr, (exported.get("3"), result.stderr)


# --- feedback/ ---------------------------------------------------------------------

def test_feedback_holds_no_expected_value_for_a_scaled_answer_or_a_first_wrong_step(klass):
    _, out, _ = klass
    staff = (out / "reports" / "scaly.md").read_text(encoding="utf-8")
    assert "scaled" in staff
    for name in ("scaly", "slip"):
        report = json.loads((out / "reports" / f"{name}.json").read_text(encoding="utf-8"))
        for suffix in ("md", "html"):
            student = (out / "feedback" / f"{name}.{suffix}").read_text(encoding="utf-8")
            for q in report["questions"]:
                if q["expected"] and len(q["expected"]) > 8 and q["verdict"] != "correct":
                    assert q["expected"] not in student
            assert "expected:" not in student.lower() and "the factor is" not in student
            assert "3 times" not in student and "factor of 3" not in student
    assert not list((out / "feedback").glob("*.json"))  # no JSON copy with expected values


# --- export consistency ------------------------------------------------------------

def test_every_export_agrees_with_the_gradebook_totals(klass):
    _, out, _ = klass
    book = gradebook_rows(out)
    sheet = graspgrade("export", out, "--to", "csv").stdout
    for row in csv.DictReader(io.StringIO(sheet)):
        assert float(row["total"]) == float(book[row["submission"]]["total"]), row
        assert float(row["penalty"]) == float(book[row["submission"]]["penalty"]), row
    gs = graspgrade("export", out, "--to", "gradescope").stdout
    by_email = {r["Email"]: float(r["Score"]) for r in csv.DictReader(io.StringIO(gs))}
    assert by_email["ivy@uni.edu"] == 0 and by_email["kim@uni.edu"] == 20
    assert by_email["lee@uni.edu"] == 20


# ----------------------------------------------------------------------------- review

def test_review_shows_no_escape_codes_from_the_students_printed_output(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = graspgrade("review", out, "--submission", "ansi", "--no-regrade", input="q\n",
                    color=True)
    assert "ansi · Q4r" in result.output and "critical radius" in result.output
    for raw in ("\x1b]0;", "\x07", "\x1b[2J", "\u202e"):
        assert raw not in result.output


def test_review_by_and_comment_with_controls_stay_inert_everywhere(klass, tmp_path):
    folder, out = copy_of_batch(*klass[:2], tmp_path)
    by = "ta\x1b[31m\nred"
    comment = '=HYPERLINK("http://x")\n<script>alert(1)</script> [x](javascript:alert(1)) \u202e'
    result = graspgrade("review", out, "--submission", "pat", "--question", "Q4r", "--verdict",
                    "correct", "--by", by, "--comment", comment)
    assert "1 submission graded again" in result.output  # only the decided one
    [made] = parse_overrides((out / "overrides.toml").read_text(encoding="utf-8"),
                             load_assignment(klass[2]))
    assert (made.by, made.comment) == (by, comment)
    pat = gradebook_rows(out)["pat"]
    assert pat["Q4r verdict"] == "correct" and "\x1b" not in pat["notes"]
    assert "\u202e" not in pat["notes"]
    html = (out / "summary.html").read_text(encoding="utf-8")
    assert "<script>alert(1)</script>" not in html
    for page in ("summary.md", "feedback/pat.md", "reports/pat.md"):
        text = (out / page).read_text(encoding="utf-8")
        shown = MarkdownIt("commonmark").enable("table").render(text)
        assert "\x1b" not in text and "<script" not in shown and "<a " not in shown, page
        assert "javascript:alert" in text  # the comment is there, as text
    page = (out / "feedback" / "pat.html").read_text(encoding="utf-8")
    assert "\x1b" not in page and "<script>alert" not in page


@pytest.mark.parametrize("tampered", [
    '{"submission": "pat"}',  # no questions
    "[1, 2]",  # not an object
    '{"questions": [{"id": "Q4r", "verdict": "needs-review"}]}',  # a question cut short
])
def test_review_of_a_damaged_report_says_so_instead_of_an_internal_error(klass, tmp_path,
                                                                         tampered):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    (out / "reports" / "pat.json").write_text(tampered, encoding="utf-8")
    result = CliRunner().invoke(main, ["review", str(out), "--submission", "pat"], input="q\n")
    assert "internal error" not in result.output and "Traceback" not in result.output, \
        result.output


def test_review_of_a_submission_whose_report_is_missing_says_so(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    (out / "reports" / "pat.json").unlink()
    result = CliRunner().invoke(main, ["review", str(out), "--submission", "pat", "--question",
                                       "Q4r", "--verdict", "correct", "--no-regrade"])
    assert result.exit_code != 0 and "pat" in result.output, result.output  # not "0 recorded"


def test_a_hand_edit_that_breaks_overrides_between_review_and_regrade_is_one_line(klass,
                                                                                  tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    (out / "overrides.toml").write_text('[[override]]\nsubmission = "pat"\nquestion = "Q4r"\n'
                                        "score = 11\n", encoding="utf-8")
    result = graspgrade("review", out, "--submission", "carl", "--question", "Q2", "--verdict",
                    "correct", code=1)
    assert "score 11 is outside 0..10" in result.output
    assert "internal error" not in result.output and "Traceback" not in result.output


def test_a_decision_whose_verdict_contradicts_its_score_is_refused(assignment):
    for verdict, score in (("correct", 0), ("incorrect", 20)):
        with pytest.raises(OverrideError):
            parse_overrides(f'[[override]]\nsubmission = "a"\nquestion = "Q1"\n'
                            f'verdict = "{verdict}"\nscore = {score}\n', assignment)


def test_an_override_error_prints_no_escape_codes_from_a_submission_name(klass, tmp_path):
    folder, out = copy_of_batch(*klass[:2], tmp_path)
    (out / "overrides.toml").write_text('[[override]]\nsubmission = "\\u001b[2Jx\\u202e"\n'
                                        'question = "Q1"\nscore = 99\n', encoding="utf-8")
    result = graspgrade("batch", folder, "--out", out, "--assignment", klass[2], code=1,
                    color=True)
    assert "score 99" in result.output
    assert "\x1b[2J" not in result.output and "\u202e" not in result.output


def test_a_huge_overrides_file_with_unicode_names_loads_quickly(assignment):
    # CPU time, not the clock: a busy machine stretches the one, never the other
    import time

    entries = "".join(f'[[override]]\nsubmission = "stü\\"dent {i} ☃\\n"\nquestion = "Q1"\n'
                      f'score = {i % 21}\ncomment = "{"x" * 1900}"\n' for i in range(3000))
    started = time.process_time()
    found = parse_overrides(entries, assignment)
    assert len(found) == 3000 and found[5].submission == 'stü"dent 5 ☃\n'
    assert time.process_time() - started < 5


# ----------------------------------------------------------------------------- small classes

def small_class(tmp_path, files):
    folder = tmp_path / "downloads"
    folder.mkdir()
    for name, source in files.items():
        if source.is_dir():
            shutil.copytree(source, folder / name)
        else:
            shutil.copy(source, folder / name)
    out = tmp_path / "out"
    graspgrade("batch", folder, "--out", out, "--jobs", "2")
    return folder, out


def test_a_file_named_batch_py_does_not_break_review_of_the_class(tmp_path):
    folder, out = small_class(tmp_path, {"pat": COURSE / "radius_printed",
                                         "batch.py": ONE_FINGER})
    assert gradebook_rows(out)["batch"]["Q1 verdict"] == "incorrect"
    problems = []
    rerun = graspgrade("batch", folder, "--out", out)
    if "0 graded now" not in rerun.output:
        problems.append(f"a rerun with nothing new grades again: {rerun.output.strip()}")
    result = CliRunner().invoke(main, ["review", str(out), "--submission", "pat",
                                       "--question", "Q4r", "--verdict", "correct",
                                       "--no-regrade"])
    if result.exit_code != 0 or "1 decision recorded" not in result.output:
        problems.append(f"review refuses: {result.output.strip()}")
    assert not problems, problems


def test_a_file_named_overrides_pinned_py_does_not_unpin_hand_written_decisions(tmp_path):
    folder, out = small_class(tmp_path, {"carl.py": Q1_ONLY})
    (out / "overrides.toml").write_text('[[override]]\nsubmission = "carl"\nquestion = "Q2"\n'
                                        'verdict = "correct"\n', encoding="utf-8")
    graspgrade("batch", folder, "--out", out)
    assert gradebook_rows(out)["carl"]["Q2 verdict"] == "correct"  # pinned to these files
    with (folder / "carl.py").open("a", encoding="utf-8") as script:
        script.write("\n# changed after the decision\n")
    shutil.copy(ONE_FINGER, folder / "overrides-pinned.py")
    graspgrade("batch", folder, "--out", out)
    assert gradebook_rows(out)["carl"]["Q2 verdict"] == "missing"  # stale
    assert "overrides-pinned" in gradebook_rows(out)
    graspgrade("batch", folder, "--out", out)  # nothing changed
    book = gradebook_rows(out)
    problems = []
    if "overrides-pinned" not in book:
        problems.append("the submission overrides-pinned vanished from the gradebook")
    if book["carl"]["Q2 verdict"] != "missing" or "not applied" not in book["carl"]["notes"]:
        problems.append(f"the stale decision was applied to changed files: {book['carl']}")
    assert not problems, problems


def test_a_decision_is_not_shown_on_another_students_entry_that_takes_its_id(tmp_path):
    folder, out = small_class(tmp_path, {"carl.py": Q1_ONLY})
    graspgrade("review", out, "--submission", "carl", "--question", "Q2", "--verdict", "correct",
           "--comment", "accepted", "--by", "tara")
    assert gradebook_rows(out)["carl"]["Q2 verdict"] == "correct"
    shutil.copytree(COURSE / "q1_only", folder / "carl")  # another student's folder "carl"
    graspgrade("batch", folder, "--out", out)
    book = gradebook_rows(out)
    assert set(book) == {"carl", "carl.py"}
    # carl.py is the same file the decision was made on; the folder is someone else's
    assert book["carl.py"]["Q2 verdict"] == "correct", book["carl.py"]["notes"]
    assert "tara" not in book["carl"]["notes"], book["carl"]["notes"]


def test_changed_gradescope_names_and_emails_reach_grades_json_on_a_rerun(tmp_path):
    folder = tmp_path / "downloads"
    folder.mkdir()
    gradescope_folder(folder, "submission_1")
    meta = folder / "submission_metadata.yml"
    meta.write_text("submission_1:\n  :submitters:\n  - :name: J\n    :sid: '1'\n",
                    encoding="utf-8")
    out = tmp_path / "out"
    graspgrade("batch", folder, "--out", out)
    meta.write_text("submission_1:\n  :submitters:\n  - :name: Jane Doe\n    :sid: '1'\n"
                    "    :email: jane@uni.edu\n", encoding="utf-8")
    graspgrade("batch", folder, "--out", out)
    [row] = grades(out)
    assert row["name"] == "Jane Doe" and row["ids"].get("email") == "jane@uni.edu", row


def test_a_submission_taken_out_of_the_folder_leaves_no_feedback_to_hand_back(klass, tmp_path):
    folder, out = copy_of_batch(*klass[:2], tmp_path)
    (folder / "carl.py").unlink()
    graspgrade("batch", folder, "--out", out, "--assignment", klass[2])
    assert "carl" not in gradebook_rows(out)
    left = sorted(p.name for p in (out / "feedback").glob("carl.*"))
    assert not left, left  # feedback/ is handed back as it is


# ----------------------------------------------------------------------------- names as bytes

def test_file_names_that_are_not_utf8_cost_only_their_own_files(tmp_path):
    """Names as some unzip tools leave them (bytes that are not UTF-8) made the batch stop
    for everyone (hashing the files), and a report's JSON unreadable: they are named, with
    what can be shown of them, and the files beside them graded."""
    import os

    folder, out = tmp_path / "downloads", tmp_path / "out"
    (folder / "carol").mkdir(parents=True)
    shutil.copy(Q1_ONLY, folder / "carol" / "Kb_left-finger.py")
    for raw in (b"\xff\xfe.py", b"notes\xff.txt"):
        (folder / "carol" / os.fsdecode(raw)).write_text("x = 1\n", encoding="utf-8")
    gradescope_folder(folder, "bob")
    graspgrade("batch", folder, "--out", out, "--jobs", "2")
    scores = {row["submission"]: row["total"] for row in grades(out)}
    assert scores == {"bob": 20.0, "carol": 20.0}
    report = json.loads((out / "reports" / "carol.json").read_text(encoding="utf-8"))
    assert sorted((e["file"], e["kind"]) for e in report["errors"]) == [
        ("notes\ufffd.txt", "unreadable"), ("\ufffd\ufffd.py", "unreadable")]
    assert all("its name is not UTF-8" in e["message"] for e in report["errors"])


def test_submissions_named_in_bytes_or_at_length_are_graded_beside_the_class(tmp_path):
    """A hand-in's own name is the id of everything the batch writes of it: one that is not
    UTF-8, or 241 bytes long (a state file's name is its id and 19 bytes more, past the 255
    a name may have), stopped the batch for the whole class, on every rerun."""
    import os

    folder, out = tmp_path / "downloads", tmp_path / "out"
    (folder / "carol").mkdir(parents=True)
    shutil.copy(Q1_ONLY, folder / "carol" / "Kb_left-finger.py")
    shutil.copy(Q1_ONLY, folder / os.fsdecode(b"b\xf6b.py"))
    shutil.copy(ONE_FINGER, folder / ("m" * 237 + ".py"))
    for _ in range(2):  # and again, with nothing new
        graspgrade("batch", folder, "--out", out, "--jobs", "2")
        rows = {row["submission"]: row for row in grades(out)}
        assert {name: row["total"] for name, row in rows.items()} == {
            "carol": 20.0, "b\ufffdb": 20.0, "m" * 120: 0.0}
    for name, said in (("b\ufffdb", "its name is not UTF-8"),
                       ("m" * 120, "its name is longer than 120 bytes")):
        report = json.loads((out / "reports" / f"{name}.json").read_text(encoding="utf-8"))
        assert said in " ".join(report["notices"]), name


def test_a_zip_whose_names_claim_utf8_falsely_is_unreadable_not_a_crash(tmp_path):
    import struct

    archive = tmp_path / "badname.zip"
    with zipfile.ZipFile(archive, "w") as zf:
        zf.writestr("zzzz.py", "x = 1\n")
    data = bytearray(archive.read_bytes())
    for signature, flags_at, name_at in ((b"PK\x03\x04", 6, 30), (b"PK\x01\x02", 8, 46)):
        at = data.index(signature)
        flags = struct.unpack_from("<H", data, at + flags_at)[0] | 0x800  # "names are UTF-8"
        struct.pack_into("<H", data, at + flags_at, flags)
        data[at + name_at:at + name_at + 4] = b"\xff\xfe\xa0z"
    archive.write_bytes(bytes(data))
    result = graspgrade("grade", archive, "--format", "json", code=0)
    report = json.loads(result.output)
    assert [(e["file"], e["kind"]) for e in report["errors"]] == [("badname.zip", "unreadable")]
    assert "not a readable zip file" in report["errors"][0]["message"]
