"""Attacks on a person's decisions and the batch that applies them: the TA's late-penalty
decisions, the review walk, the batch's memory of its assignment, decisions that follow
renamed submissions, the student's copy, the end-of-batch notes, and zips unpacked inside
a submission folder.

Tests are named for a behaviour the grader should have; the ones that fail on the code they
were written against are listed in the red-team report (not marked xfail on purpose).
"""

import csv
import io
import json
import os
import shutil
import zipfile

import pytest
from click.testing import CliRunner
from markdown_it import MarkdownIt

import autograder.sandbox.submission
from autograder.authoring.assignment import load_assignment
from autograder.cli.main import main
from autograder.course.batch import decision_names, files_hash
from autograder.course.downloads import discover
from autograder.course.gradebook import waiting
from autograder.course.overrides import (
    LATE,
    Override,
    OverrideError,
    decisions,
    owners,
    parse_overrides,
)
from autograder.report.safetext import printable
from autograder.sandbox import collect
from autograder.storage import remove_tree
from conftest import FIXTURES, SAMPLES, copy_of_batch, gradebook_rows, graspgrade

COURSE = FIXTURES / "course"
Q1_ONLY = COURSE / "q1_only" / "Kb_left-finger.py"  # Q1 right: 20 points
POLICY = ("\n[late]\ndue = 2026-10-02T23:59:00-07:00\nper_day = 0.10\nflagged = 0.10\n"
          "max = 0.30\n")
EVIL = "zz\u202e\x1b[2J\nnote: nothing waits for a person"  # a folder name
METADATA = """\
submission_1:
  :submitters:
  - :name: Kim Group
    :sid: '55'
    :email: kim@uni.edu
  - :name: Lee Group
    :sid: '56'
    :email: lee@uni.edu
  :created_at: 2026-10-03 12:00:00.000000 -07:00
submission_2:
  :submitters:
  - :name: Uma Unreadable
    :sid: '66'
    :email: uma@uni.edu
  :created_at: sometime next week
"""


def grades(out):
    return json.loads((out / "grades.json").read_text(encoding="utf-8"))["rows"]


def read(path):
    return path.read_text(encoding="utf-8")


def invoke(*args, input=None):
    """The command line, whatever its exit code."""
    return CliRunner().invoke(main, [str(a) for a in args], input=input)


def no_crash(result):
    assert "internal error" not in result.output and "Traceback" not in result.output, \
        result.output[-3000:]
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)


# ----------------------------------------------------------------------------- one class

@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """One class graded once against week 3 with a late policy (10 a day, 10 for a Canvas
    flag, at most 30): two needs-review hand-ins (one with a hostile folder name), two
    on-time scripts, a Canvas late flag, a Gradescope group a day late and a Gradescope
    upload whose time cannot be read (its late penalty waits for a person)."""
    root = tmp_path_factory.mktemp("admin2")
    folder = root / "downloads"
    folder.mkdir()
    shutil.copytree(COURSE / "radius_printed", folder / "pat")
    shutil.copytree(COURSE / "radius_printed", folder / EVIL)
    shutil.copy(Q1_ONLY, folder / "amy.py")
    shutil.copy(Q1_ONLY, folder / "carl.py")
    shutil.copy(Q1_ONLY, folder / "bob_late_3_30_Kb_left-finger.py")
    for n in (1, 2):
        (folder / f"submission_{n}").mkdir()
        shutil.copy(Q1_ONLY, folder / f"submission_{n}" / "Kb_left-finger.py")
    (folder / "submission_metadata.yml").write_text(METADATA, encoding="utf-8")
    assignment = root / "assignment.toml"
    assignment.write_text(read(SAMPLES.parent / "assignment.toml") + POLICY, encoding="utf-8")
    out = root / "out"
    result = graspgrade("batch", folder, "--out", out, "--jobs", "4", "--assignment",
                        assignment)
    return folder, out, assignment, result.output


def test_the_class_is_graded_as_the_policy_says(klass):
    _, out, _, _ = klass
    book = gradebook_rows(out)
    assert (book["bob_3"]["total"], book["bob_3"]["penalty"]) == ("10", "10")
    assert book["submission_1"]["total"] == "10"
    assert "late penalty to decide by hand" in book["submission_2"]["notes"]
    assert book["pat"]["status"] == "needs-review"


# --- end-of-batch notes --------------------------------------------------------------

def test_a_folder_name_cannot_forge_a_line_of_the_end_of_batch_notes(klass):
    """A name holding a newline must not start a line of its own on stderr: here it would
    print "note: nothing waits for a person" right under the real note."""
    _, _, _, output = klass
    assert "\x1b" not in output and "\u202e" not in output
    forged = [line for line in output.splitlines()
              if line.startswith("note: nothing waits for a person")]
    assert not forged, output


def test_a_review_item_header_cannot_be_split_by_a_hostile_name(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = graspgrade("review", out, "--no-regrade", input="s\ns\ns\ns\n")
    assert "\x1b" not in result.output and "\u202e" not in result.output
    assert not [line for line in result.output.splitlines()
                if line.startswith("note: nothing waits")], result.output


def test_thousands_of_waiting_items_make_short_notes():
    class R:
        def __init__(self, n):
            self.submission, self.status, self.stale, self.penalty = \
                f"s{n}", "needs-review", ["Q1"], None

    lines = waiting([R(n) for n in range(5000)], [])
    assert len(lines) == 3 and all(len(line) < 400 for line in lines), lines
    assert lines[0].startswith("5000 submissions need review") and lines[0].endswith(", ...")


def test_an_unknown_submission_suggestion_prints_no_escape_codes(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = invoke("review", out, "--submission", "zz", "--no-regrade")
    no_crash(result)
    assert result.exit_code != 0 and "did you mean" in result.output
    assert "\x1b" not in result.output and "\u202e" not in result.output


# --- interactive review ----------------------------------------------------------------

def test_a_nan_typed_as_partial_points_is_asked_again(klass, tmp_path):
    """click's FloatRange lets "nan" through (every comparison with it is false); the
    decision then fails its check and the whole review stops with an error."""
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = invoke("review", out, "--submission", "pat", "--no-regrade",
                    input="p\nnan\n5\n\n")
    no_crash(result)
    assert result.exit_code == 0 and "1 decision recorded" in result.output, \
        result.output[-1500:]
    [made] = parse_overrides(read(out / "overrides.toml"), load_assignment(klass[2]))
    assert (made.submission, made.verdict, made.score) == ("pat", "partial", 5)


def test_an_overlong_comment_does_not_end_the_walk_and_earlier_decisions_are_applied(
        klass, tmp_path):
    """The first decision is recorded; the last one's comment is over 2000 characters. Now
    review stops with an error: that item is lost, and the first is in overrides.toml but
    not applied (no regrade), so the gradebook still says needs-review."""
    _, out = copy_of_batch(*klass[:2], tmp_path)
    # pat: correct; submission_2 (its late penalty): skip; the hostile name: correct
    result = invoke("review", out, input="c\nfine\ns\nc\n" + "x" * 2500 + "\nshorter\n")
    no_crash(result)
    assert result.exit_code == 0, result.output[-1500:]
    assert gradebook_rows(out)["pat"]["Q4r verdict"] == "correct"


def test_quitting_keeps_earlier_decisions_and_regrades_only_those(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = graspgrade("review", out, input="c\n\x1b[2J\u202e\x00ctl\nq\n")
    assert "1 decision recorded" in result.output
    assert "1 submission graded again" in result.output
    book = gradebook_rows(out)
    assert book["pat"]["Q4r verdict"] == "correct" and "\x1b" not in book["pat"]["notes"]
    assert book[printable(EVIL)]["Q4r verdict"] == "needs-review"
    assert "submission_2" in result.output  # the walk stopped at its late penalty
    [made] = parse_overrides(read(out / "overrides.toml"), load_assignment(klass[2]))
    assert made.comment == "\x1b[2J\u202e\x00ctl"
    page = read(out / "feedback" / "pat.md")
    assert "\x1b" not in page and "\u202e" not in page and "\x00" not in page


def test_eof_in_the_middle_of_a_decision_records_nothing_and_no_traceback(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    for text in ("", "c\n", "p\n", "p\n3\n"):
        result = invoke("review", out, "--no-regrade", input=text)
        no_crash(result)
        assert result.exit_code == 0 and "0 decisions recorded" in result.output, text
    assert not (out / "overrides.toml").exists()


def test_garbage_and_huge_answers_to_the_lateness_prompt_are_asked_again(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    answers = ["x" * 1_000_000, "nan", "inf", "-inf", "-1", "1e999", "101", "0x10", "\x1b[2J",
               "s"]
    result = invoke("review", out, "--submission", "submission_2", "--no-regrade",
                    input="\n".join(answers) + "\n")
    no_crash(result)
    assert result.exit_code == 0 and "0 decisions recorded" in result.output
    assert result.output.count("a number from 0 to 100, s or q") == len(answers) - 1
    assert "points to take for lateness" in result.output


# --- hand-written penalty entries -------------------------------------------------------

@pytest.mark.parametrize("entry", [
    'penalty = 5\nquestion = "Q1"',
    'penalty = 5\nverdict = "correct"',
    'penalty = 5\nscore = 5',
    "penalty = -1",
    "penalty = 101",
    "penalty = 1e400",
    "penalty = nan",
    "penalty = inf",
    "penalty = -inf",
    "penalty = true",
    'penalty = "5"',
    "penalty = [5]",
    "penalty = 1979-05-27",
])
def test_a_penalty_entry_with_a_wrong_key_or_value_is_refused(assignment, entry):
    with pytest.raises(OverrideError):
        parse_overrides(f'[[override]]\nsubmission = "amy"\n{entry}\n', assignment)


@pytest.mark.parametrize("value", ["nan", "inf", "-1", "1e400", "101"])
def test_review_penalty_out_of_range_is_one_line(klass, tmp_path, value):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = invoke("review", out, "--submission", "amy", "--penalty", value, "--no-regrade")
    no_crash(result)
    assert result.exit_code != 0 and not (out / "overrides.toml").exists(), result.output


def test_review_penalty_with_a_question_is_refused(klass, tmp_path):
    _, out = copy_of_batch(*klass[:2], tmp_path)
    result = invoke("review", out, "--submission", "amy", "--penalty", "3", "--question", "Q1",
                    "--no-regrade")
    assert result.exit_code == 2 and not (out / "overrides.toml").exists()


def test_of_two_penalty_entries_the_last_wins(assignment):
    made = parse_overrides('[[override]]\nsubmission = "amy"\npenalty = 5\n'
                           '[[override]]\nsubmission = "amy"\npenalty = 7\n', assignment)
    found = decisions(made, "hash", {})
    assert list(found) == [LATE] and found[LATE].override.penalty == 7


# --- decisions made, then the files change ----------------------------------------------

@pytest.fixture(scope="module")
def decided(klass, tmp_path_factory):
    """The class with decisions: a penalty bigger than the score on an on-time script
    (amy, with a hostile comment), a smaller penalty than the policy's (bob), one for the
    Gradescope group, a question (asked for in lower case) for carl; graded, then amy's,
    bob's and carl's files change and the batch runs again."""
    root = tmp_path_factory.mktemp("decided")
    folder, out = copy_of_batch(*klass[:2], root)
    comment = '<script>alert(1)</script> [x](javascript:alert(1)) \x1b[2J\u202e =1+1'
    for args in (("amy", "--penalty", "30", "--comment", comment),
                 ("bob_3", "--penalty", "5"), ("submission_1", "--penalty", "3"),
                 ("carl", "--question", "q2", "--verdict", "correct", "--comment", "ok")):
        graspgrade("review", out, "--submission", *args, "--by", "tara", "--no-regrade")
    graspgrade("batch", folder, "--out", out)
    pages = {p: read(out / p) for sub in ("feedback", "reports")
             for p in (f"{sub}/amy.md", f"{sub}/amy.html", f"{sub}/carl.md",
                       f"{sub}/carl.html")}
    before = (gradebook_rows(out), grades(out), pages)
    for name in ("amy.py", "carl.py", "bob_late_3_30_Kb_left-finger.py"):
        with (folder / name).open("a", encoding="utf-8") as script:
            script.write("\n# handed in again\n")
    rerun = graspgrade("batch", folder, "--out", out)
    return folder, out, before, rerun.output


def test_penalty_decisions_apply_and_never_leave_a_negative_total(decided):
    _, _, (book, rows, _), _ = decided
    amy, bob = book["amy"], book["bob_3"]
    assert (amy["total"], amy["penalty"], amy["late"]) == ("0", "30", "yes"), amy
    assert (bob["total"], bob["penalty"]) == ("15", "5"), bob
    group = [r for r in rows if r["submission"] == "submission_1"]
    assert [(r["name"], r["total"], r["penalty"]) for r in group] == [
        ("Kim Group", 17.0, 3.0), ("Lee Group", 17.0, 3.0)]
    assert not any(r["pending"] for r in group)
    assert book["carl"]["Q2 verdict"] == "correct" and book["carl"]["total"] == "40"


def test_who_took_a_late_penalty_is_said_in_the_staff_gradebook(decided):
    """A question's decision says "overridden by tara" in the notes; a penalty decision
    says only "course staff decided", so staff cannot tell who took the points."""
    _, _, (book, _, pages), _ = decided
    assert "tara" in book["carl"]["notes"]
    assert "tara" in book["bob_3"]["notes"], book["bob_3"]["notes"]


def test_the_students_copy_says_course_staff_and_the_comment_nothing_more(decided):
    _, _, (_, _, pages), _ = decided
    for suffix in ("md", "html"):
        carl, staff = pages[f"feedback/carl.{suffix}"], pages[f"reports/carl.{suffix}"]
        assert "course staff" in carl and "ok" in carl
        assert "tara" not in carl and "grader's verdict" not in carl.replace("&#39;", "'")
        assert "tara" in staff
        amy = pages[f"feedback/amy.{suffix}"]
        assert "course staff decided to take 30 points" in amy and "tara" not in amy


def test_a_hostile_penalty_comment_stays_inert(decided):
    _, _, (book, _, pages), _ = decided
    assert "\x1b" not in book["amy"]["notes"] and "\u202e" not in book["amy"]["notes"]
    for name in ("feedback/amy.md", "reports/amy.md"):
        shown = MarkdownIt("commonmark").enable("table").render(pages[name])
        assert "\x1b" not in pages[name] and "<script" not in shown and "<a " not in shown
    for name in ("feedback/amy.html", "reports/amy.html"):
        assert "<script>alert" not in pages[name] and "\x1b" not in pages[name]


def test_stale_penalty_decisions_are_not_applied_and_stay_out_of_exports(decided):
    _, out, _, output = decided
    book = gradebook_rows(out)
    assert (book["amy"]["total"], book["amy"]["late"]) == ("20", ""), book["amy"]
    assert (book["bob_3"]["total"], book["bob_3"]["penalty"]) == ("10", "10")
    assert "not applied" in book["amy"]["notes"] and "not applied" in book["bob_3"]["notes"]
    assert book["submission_1"]["total"] == "17"  # its files did not change
    assert "decisions are stale" in output and "amy late penalty" in output
    rows = {r["submission"]: r for r in grades(out)}
    assert rows["amy"]["pending"] and rows["bob_3"]["pending"] and rows["carl"]["pending"]
    canvas = graspgrade("export", out, "--to", "canvas", "--column", "Week 3 (1)").stdout
    assert "3" not in {r["ID"] for r in csv.DictReader(io.StringIO(canvas))}
    gs = graspgrade("export", out, "--to", "gradescope").stdout
    by_email = {r["Email"]: r["Score"] for r in csv.DictReader(io.StringIO(gs))}
    assert by_email.get("kim@uni.edu") == "17" and "uma@uni.edu" not in by_email


def test_stale_decisions_do_not_reach_the_students_copy(decided):
    _, out, _, _ = decided
    for name in ("carl", "amy"):
        for suffix in ("md", "html"):
            student = read(out / "feedback" / f"{name}.{suffix}")
            staff = read(out / "reports" / f"{name}.{suffix}")
            assert "tara" not in student and "not applied" not in student, (name, suffix)
            assert "decided to take" not in student
            if name == "carl":
                assert "not applied" in staff


def test_review_walks_stale_late_penalty_decisions(decided):
    """The batch says "2 decisions are stale: amy late penalty, bob_3 late penalty ...
    decide them with `graspgrade review`", and their grades stay out of every export until
    then; but review lists only carl's question: "nothing waits" for amy and bob."""
    _, out, _, _ = decided
    result = graspgrade("review", out, "--no-regrade", input="s\n" * 20)
    headers = [line for line in result.output.splitlines() if " · " in line]
    assert any(h.startswith("amy · late penalty") for h in headers), headers
    assert any(h.startswith("bob_3 · late penalty") for h in headers), headers
    assert any(h.startswith("carl · Q2") for h in headers), headers


# ----------------------------------------------------------------------------- renames

def test_identical_files_in_two_entries_hash_differently(tmp_path):
    """Copying: two students hand in the same bytes; a decision about one (by its files'
    hash) must not follow to the other."""
    for name in ("alice.py", "bob.py"):
        shutil.copy(Q1_ONLY, tmp_path / name)
    for name in ("ann_1_10_x.py", "ann_2_11_x.py"):
        shutil.copy(Q1_ONLY, tmp_path / name)
    for name in ("submission_1", "submission_2"):
        (tmp_path / name).mkdir()
        shutil.copy(Q1_ONLY, tmp_path / name / "x.py")
    entries = discover(tmp_path)
    hashes = [files_hash(e) for e in entries]
    assert len(entries) == 6 and len(set(hashes)) == 6


def test_a_forged_files_hash_does_not_move_a_decision_to_another_student(tmp_path):
    shutil.copy(Q1_ONLY, tmp_path / "alice.py")
    (tmp_path / "bob.py").write_text("x = 1\n", encoding="utf-8")
    entries = {e.name: e for e in discover(tmp_path)}
    h = {n: files_hash(e) for n, e in entries.items()}
    names = decision_names(list(entries.values()))
    forged = Override("alice", "Q1", "correct", 20.0, files=h["bob"])
    owned, lost = owners([forged], {n: (names[n], h[n]) for n in entries}, {})
    assert owned["alice"] == [forged] and owned["bob"] == [] and not lost
    assert decisions(owned["alice"], h["alice"], {})["Q1"].stale


def test_canvas_students_sharing_a_login_are_told_apart(tmp_path):
    shutil.copy(Q1_ONLY, tmp_path / "bob_3_30_x.py")
    shutil.copy(Q1_ONLY, tmp_path / "bob_4_40_x.py")
    shutil.copy(Q1_ONLY, tmp_path / "bob.py")  # and a plain file named like their login
    entries = discover(tmp_path)
    assert sorted(e.name for e in entries) == ["bob", "bob_3", "bob_4"]
    names = decision_names(entries)
    h = {e.name: files_hash(e) for e in entries}
    table = {n: (names[n], h[n]) for n in names}
    for said, owner in (("bob (3)", "bob_3"), ("bob_4", "bob_4"), ("bob", "bob")):
        owned, lost = owners([Override(said, "Q1", "correct", 20.0)], table, {})
        assert [sid for sid, found in owned.items() if found] == [owner], said
    # a decision review made on bob_3's files, named by the login alone, stays off bob_4
    owned, _ = owners([Override("bob", "Q1", "correct", 20.0, files=h["bob_3"])], table, {})
    assert not owned["bob_4"]


# ----------------------------------------------------------------------------- batch memory

@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """One script graded with paths relative to the working folder and a late policy (the
    toml of ``klass``, whose reference answers are then cached already)."""
    root = tmp_path_factory.mktemp("tiny")
    (root / "dl").mkdir()
    shutil.copy(Q1_ONLY, root / "dl" / "amy.py")
    (root / "assignment.toml").write_text(read(SAMPLES.parent / "assignment.toml") + POLICY,
                                          encoding="utf-8")
    here = os.getcwd()
    os.chdir(root)
    try:
        graspgrade("batch", "dl", "--out", "out", "--assignment", "assignment.toml")
    finally:
        os.chdir(here)
    return root


def private_tiny(tiny, tmp_path):
    """A copy of ``tiny`` whose batch remembers the copy's folder and assignment."""
    shutil.copytree(tiny, tmp_path / "t")
    root = tmp_path / "t"
    state = root / "out" / "state" / "batch.json"
    state.write_text(json.dumps({"folder": str(root / "dl"),
                                 "assignment": str(root / "assignment.toml")}), encoding="utf-8")
    return root


def test_a_rerun_from_another_folder_reuses_the_remembered_assignment(tiny, tmp_path):
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        result = graspgrade("batch", tiny / "dl", "--out", tiny / "out")
    finally:
        os.chdir(here)
    assert "note: grading against" in result.output and "assignment.toml" in result.output
    assert "0 graded now" in result.output, result.output


def test_a_changed_assignment_file_is_graded_again(tiny, tmp_path):
    root = private_tiny(tiny, tmp_path)
    text = read(root / "assignment.toml").replace("flagged = 0.10", "flagged = 0.20")
    (root / "assignment.toml").write_text(text, encoding="utf-8")
    result = graspgrade("batch", root / "dl", "--out", root / "out")
    assert "1 graded now" in result.output, result.output


def test_a_remembered_assignment_that_is_gone_is_an_error(tiny, tmp_path):
    root = private_tiny(tiny, tmp_path)
    (root / "assignment.toml").unlink()
    result = invoke("batch", root / "dl", "--out", root / "out")
    no_crash(result)
    assert result.exit_code == 1 and "which is gone" in result.output


@pytest.mark.parametrize("what", ["binary", "not toml", "folder", "fifo"])
def test_a_remembered_path_to_something_else_is_one_line(tiny, tmp_path, what):
    root = private_tiny(tiny, tmp_path)
    target = root / "thing"
    if what == "binary":
        target.write_bytes(b"\xff\xfe\x00\x01" * 1000)
    elif what == "not toml":
        target.write_text("this is = not [toml\n", encoding="utf-8")
    elif what == "folder":
        target.mkdir()
    else:
        os.mkfifo(target)
    (root / "out" / "state" / "batch.json").write_text(
        json.dumps({"folder": str(root / "dl"), "assignment": str(target)}), encoding="utf-8")
    result = invoke("batch", root / "dl", "--out", root / "out")
    no_crash(result)
    assert result.exit_code == 1 and "thing" in result.output, result.output


def test_a_damaged_batch_memory_does_not_silently_drop_the_late_policy(tiny, tmp_path):
    """batch.json with a wrong type is read as no memory at all: the batch then grades
    against the bundled assignment, without its late policy, and says nothing."""
    root = private_tiny(tiny, tmp_path)
    (root / "out" / "state" / "batch.json").write_text(
        json.dumps({"folder": str(root / "dl"), "assignment": 42}), encoding="utf-8")
    result = invoke("batch", root / "dl", "--out", root / "out")
    no_crash(result)
    assert result.exit_code != 0 or "batch.json" in result.output, result.output


def test_out_reused_for_another_folder_grades_that_folder(tiny, tmp_path):
    root = private_tiny(tiny, tmp_path)
    other = root / "other"
    other.mkdir()
    (other / "amy.py").write_text("x = 1\n", encoding="utf-8")
    result = graspgrade("batch", other, "--out", root / "out")
    assert "1 graded now" in result.output
    assert gradebook_rows(root / "out")["amy"]["total"] == "0"
    state = json.loads(read(root / "out" / "state" / "batch.json"))
    assert state["folder"] == str(other.resolve())


# ----------------------------------------------------------------------------- zips in a folder

def laid_out(folder):
    submission = collect(folder)
    try:
        files = sorted(p.relative_to(submission.root).as_posix()
                       for p in submission.root.rglob("*") if p.is_file())
        contents = {f: (submission.root / f).read_bytes() for f in files if len(files) < 50}
        return files, contents, [(e.file, e.message) for e in submission.problems]
    finally:
        remove_tree(submission.root)


def test_zips_in_a_folder_share_the_submissions_file_count(tmp_path, monkeypatch):
    """Each zip counted as one file of the folder: zips of many empty files laid out far
    more files than a submission may have (here the cap is 100, as it were)."""
    monkeypatch.setattr(autograder.sandbox.submission, "MAX_SUBMISSION_ENTRIES", 100)
    for z in range(3):
        with zipfile.ZipFile(tmp_path / f"part{z}.zip", "w") as zf:
            for i in range(60):
                zf.writestr(f"f{i}.txt", "")
    files, _, problems = laid_out(tmp_path)
    assert len(files) <= 100 and any("left for the submission" in m for _, m in problems), \
        (len(files), problems[:3])


def test_an_upper_case_zip_is_unpacked_and_a_zip_inside_it_is_not(tmp_path):
    inner = io.BytesIO()
    with zipfile.ZipFile(inner, "w") as zf:
        zf.writestr("deep.py", "x = 1\n")
    with zipfile.ZipFile(tmp_path / "HW.ZIP", "w") as zf:
        zf.writestr("hw.py", "x = 1\n")
        zf.writestr("inner.zip", inner.getvalue())
        zf.writestr("../escape.py", "x = 1\n")
        zf.writestr("/abs.py", "x = 1\n")
        zf.writestr("ok/..\\..\\win.py", "x = 1\n")
    files, _, problems = laid_out(tmp_path)
    assert files == ["HW.ZIP/hw.py", "HW.ZIP/inner.zip"], files
    assert sum("outside the archive" in m for _, m in problems) == 3, problems


def test_a_zip_named_like_a_folder_beside_it_loses_no_file_silently(tmp_path):
    """hw.zip and hw/ both hold hw.py: the zip is unpacked into hw/ and the folder's file
    is then copied over it: one of the student's two versions is gone, unsaid."""
    with zipfile.ZipFile(tmp_path / "hw.zip", "w") as zf:
        zf.writestr("hw.py", "from_zip = 1\n")
    (tmp_path / "hw").mkdir()
    (tmp_path / "hw" / "hw.py").write_text("from_folder = 1\n", encoding="utf-8")
    files, contents, problems = laid_out(tmp_path)
    kept = b"".join(contents.values())
    assert (b"from_zip" in kept and b"from_folder" in kept) or problems, (files, problems)


def test_a_zip_named_like_a_file_beside_it_keeps_both(tmp_path):
    (tmp_path / "hw").write_text("plain\n", encoding="utf-8")
    with zipfile.ZipFile(tmp_path / "hw.zip", "w") as zf:
        zf.writestr("hw.py", "x = 1\n")
    files, _, problems = laid_out(tmp_path)
    assert files == ["hw", "hw.zip/hw.py"] and not problems, (files, problems)


# ----------------------------------------------------------------------------- small leaks

def test_a_hand_written_at_that_is_no_date_is_refused(assignment):
    """``at`` is shown as the decision's date, in the student's copy too: text that is not
    one ("tara Smith, overruling the professor") is refused, not shown."""
    with pytest.raises(OverrideError, match="is not a date and time"):
        parse_overrides('[[override]]\nsubmission = "carl"\nquestion = "Q2"\n'
                        'verdict = "correct"\nby = "tara"\n'
                        'at = "tara Smith, overruling the professor"\n', assignment)


def test_a_penalty_decision_follows_its_files_when_the_submission_is_renamed(tmp_path):
    shutil.copy(Q1_ONLY, tmp_path / "carl.py")
    [before] = discover(tmp_path)
    made = Override("carl", "", "", 0.0, files=files_hash(before), penalty=5.0)
    (tmp_path / "carl").mkdir()  # another student's folder takes the id "carl"
    shutil.copy(Q1_ONLY, tmp_path / "carl" / "Kb_left-finger.py")
    entries = discover(tmp_path)
    names = decision_names(entries)
    owned, lost = owners([made], {e.name: (names[e.name], files_hash(e)) for e in entries},
                         {})
    assert owned["carl.py"] == [made] and owned["carl"] == [] and not lost
    assert not decisions(owned["carl.py"], files_hash(before), {})[LATE].stale
