"""What an LMS download says besides the files: students, ids, late flags, resubmissions."""

import json
import os
import stat
import subprocess
import sys
from datetime import datetime, timedelta, timezone

import pytest
import yaml

from autograder.authoring.assignment import AssignmentError, LatePolicy, load_assignment
from autograder.course.batch import Lateness, lateness
from autograder.course.downloads import MAX_METADATA_BYTES, Entry, Student, discover
from autograder.course.gradebook import Row, summarise
from autograder.course.overrides import Decision, Override
from autograder.storage import write_atomically
from conftest import SAMPLES

DUE = datetime(2026, 10, 2, 23, 59, tzinfo=timezone(timedelta(hours=-7)))


def touch(folder, *names):
    for name in names:
        (folder / name).write_text("x = 1\n", encoding="utf-8")


def test_a_canvas_resubmission_is_graded_in_its_newest_version_and_said_so(tmp_path):
    touch(tmp_path, "doejohn_23456_1001_Kb_left-finger.py",
          "doejohn_late_23456_1002_Kb_left-finger-1.py",
          "doejohn_23456_1003_Kj_left-finger.py")
    [entry] = discover(tmp_path)
    assert [p.name for p in entry.paths] == ["doejohn_23456_1003_Kj_left-finger.py",
                                             "doejohn_late_23456_1002_Kb_left-finger-1.py"]
    assert entry.set_aside == ("Kb_left-finger.py",)
    assert entry.late  # the graded version is the late one
    assert entry.notices == ("2 versions of Kb_left-finger.py: graded the newest, "
                             "Kb_left-finger-1.py, and set aside Kb_left-finger.py",)
    assert entry.students == (Student("doejohn", canvas="23456"),)
    assert entry.student == "doejohn (23456)"


def test_versions_are_ordered_by_number_then_by_canvas_file_id(tmp_path):
    touch(tmp_path, "ann_1_10_kb-2.py", "ann_1_11_kb-10.py", "ann_1_12_kb.py",
          "bob_2_30_kj.py", "bob_2_20_kj.py")
    ann, bob = discover(tmp_path)
    assert [p.name for p in ann.paths] == ["ann_1_11_kb-10.py"]
    assert set(ann.set_aside) == {"kb-2.py", "kb.py"}
    assert [p.name for p in bob.paths] == ["bob_2_30_kj.py"]  # the later upload
    assert not ann.late and not bob.late


def test_an_older_late_version_does_not_make_the_newest_late(tmp_path):
    touch(tmp_path, "ann_late_1_10_kb.py",
          "ann_1_11_kb-1.py")
    [ann] = discover(tmp_path)
    assert not ann.late and ann.set_aside == ("kb.py",)


def test_gradescope_metadata_gives_every_submitter_with_ids_and_the_upload_time(tmp_path):
    for folder in ("submission_1", "submission_2"):
        (tmp_path / folder).mkdir()
        touch(tmp_path / folder, "Kb.py")
    (tmp_path / "submission_metadata.yml").write_text(
        "submission_1:\n"
        "  :submitters:\n"
        "  - :name: Jane Doe\n    :sid: '4242'\n    :email: jd@uni.edu\n"
        "  - :sid: '77'\n    :name: Bo Li\n"
        "  :created_at: 2026-10-03 01:30:00.123456789 -07:00\n"
        "  :history:\n  - :created_at: 2026-09-01 00:00:00 +00:00\n    :name: not a student\n"
        "submission_2:\n  :submitters:\n  - :name: Al Ng\n", encoding="utf-8")
    one, two = discover(tmp_path)
    assert one.students == (Student("Jane Doe", sid="4242", email="jd@uni.edu"),
                            Student("Bo Li", sid="77"))
    assert one.student == "Jane Doe (4242), Bo Li (77)"
    assert one.submitted == datetime(2026, 10, 3, 1, 30, tzinfo=timezone(timedelta(hours=-7)))
    assert two.students == (Student("Al Ng"),) and two.submitted is None


def gradescope_download(folder, metadata, *submissions):
    """A Gradescope export: a folder per submission and the class's metadata file."""
    for name in submissions or ("submission_1",):
        (folder / name).mkdir()
        touch(folder / name, "Kb.py")
    path = folder / "submission_metadata.yml"
    if isinstance(metadata, bytes):
        path.write_bytes(metadata)
    else:
        path.write_text(metadata, encoding="utf-8")


def test_a_name_folded_after_an_escaped_quote_invents_no_submitter(tmp_path):
    """A single-quoted name that the emitter folds right after a doubled quote: the line
    ends in a quote, and its next line reads like another submitter's email."""
    name = "'t Hooft " + "a" * 55 + " O' - :email: friend@uni.edu"
    text = yaml.safe_dump({"submission_1": {
        ":submitters": [{":name": name, ":sid": "4242", ":email": "jd@uni.edu"}],
        ":created_at": "2026-10-03 01:30:00.123456789 -07:00"}}, sort_keys=False)
    assert any(line.endswith("''") for line in text.splitlines())  # folded where it matters
    gradescope_download(tmp_path, text)
    [one] = discover(tmp_path)
    assert one.students == (Student(name, sid="4242", email="jd@uni.edu"),)
    assert one.submitted == datetime(2026, 10, 3, 1, 30, tzinfo=timezone(timedelta(hours=-7)))
    assert not one.notices


@pytest.mark.parametrize("spaces", [40_000, 400_000])
def test_a_name_with_a_long_run_of_spaces_is_read_in_linear_time(tmp_path, spaces):
    """(In a process of its own, with a timeout only a runaway reading reaches: the file is
    well under the size limit, and a quadratic reading of it takes minutes.)"""
    gradescope_download(tmp_path, "submission_1:\n  :submitters:\n  - :name: Ann"
                        + " " * spaces + "Lee\n    :sid: '7'\n    :email: ann@uni.edu\n"
                        "  :created_at: 2026-10-03 01:30:00 -07:00\n")
    code = ("import json, sys; from pathlib import Path; from autograder.course.downloads "
            "import discover; [e] = discover(Path(sys.argv[1])); "
            "print(json.dumps([[s.name, s.sid, s.email] for s in e.students] + [e.uploaded, "
            "list(e.notices)]))")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == [["Ann" + " " * spaces + "Lee", "7", "ann@uni.edu"],
                                       "2026-10-03 01:30:00 -07:00", []]


def bomb():
    """Ten lists of nine aliases of the list before: 9**10 submitters written out."""
    lines = ["submission_1:", "  :submitters: &l0 [{':name': Lol, ':sid': '1'}]"]
    lines += [f"  :l{n}: &l{n} [{', '.join([f'*l{n - 1}'] * 9)}]" for n in range(1, 11)]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("metadata, note", [
    (bomb(), "holds more than 100,000 values, each alias counted as the values it names"),
    ("submission_1: &a {':submitters': [*a]}\n", "has an alias inside the value it names"),
    ("- submission_1\n- :submitters:\n", "is a list, not a mapping of submissions"),
    ("just a sentence\n", "is text, not a mapping of submissions"),
    (bytes(range(256)) * 4, "is not valid YAML (unacceptable character #x0000"),
    ("submission_1:\n\t:submitters:\n", "is not valid YAML (found character"),
    ("submission_1:\n  :submitters:\n  - :name: Ann\n    :sid: '7'\n"
     + "# a comment\n" * (MAX_METADATA_BYTES // 12), "is larger than 1 MB"),
], ids=["alias bomb", "alias loop", "a list", "text", "binary junk", "tab indent", "over 1 MB"])
def test_unreadable_gradescope_metadata_is_a_notice_of_each_submission(tmp_path, metadata,
                                                                        note):
    gradescope_download(tmp_path, metadata, "submission_1", "submission_2")
    touch(tmp_path, "carl.py")
    carl, one, two = discover(tmp_path)
    for entry in (one, two):
        assert entry.students == (Student(entry.name),)
        assert entry.notices[0].startswith("Gradescope's submission_metadata.yml "), entry.notices
        assert note in entry.notices[0] and entry.notices[0].endswith(": not read")
        assert "no student of this submission is known" in entry.notices[-1]
    assert carl.students == (Student("carl"),) and not carl.notices


def test_a_submission_of_the_wrong_shape_costs_only_itself(tmp_path):
    gradescope_download(tmp_path, (
        "submission_1:\n  :submitters: {':name': Ann}\n  :created_at: [2026]\n"
        "submission_2:\n  :submitters:\n  - Bo Li\n  - :name: [Cy]\n    :sid: !!int 5\n"
        "    :email: cy@uni.edu\n"
        "submission_3:\n  :submitters:\n  - :name: Di Ng\n    :sid: 0042\n"
        "  :created_at: 2026-10-03 01:30:00 -07:00\n  :grader: !ruby/object:User {id: 3}\n"),
        "submission_1", "submission_2", "submission_3", "submission_4")
    one, two, three, four = discover(tmp_path)
    assert one.notices == (
        "in Gradescope's submission_metadata.yml, submission_1's :submitters: is a mapping, "
        "not a list",
        "in Gradescope's submission_metadata.yml, submission_1's :created_at: is a list, "
        "not text",
        "no student of this submission is known from Gradescope's metadata: it is named by "
        "its folder, with no id an LMS export could match")
    assert two.students == (Student("submission_2", email="cy@uni.edu"),)
    assert [n.split(", ", 1)[1] for n in two.notices] == [
        "submission_2's submitter 1 is text, not a mapping",
        "submission_2's submitter 2's :name: is a list, not text",
        "submission_2's submitter 2's :sid: is of type int, not text"]
    # the rest as written: an SID is no octal number, an upload time no YAML timestamp, and
    # a Ruby object elsewhere is no error
    assert three.students == (Student("Di Ng", sid="0042"),) and not three.notices
    assert three.uploaded == "2026-10-03 01:30:00 -07:00"
    assert four.students == (Student("submission_4"),) and not four.notices  # not in the file


def test_a_folder_s_own_metadata_gives_its_students_when_the_class_s_cannot(tmp_path):
    gradescope_download(tmp_path, b"\xff\xfe\x00junk", "submission_1", "submission_2")
    (tmp_path / "submission_1" / "submission_metadata.yml").write_text(
        ":submitters:\n- :name: Ann Lee\n  :sid: '7'\n", encoding="utf-8")
    (tmp_path / "submission_2" / "submission_metadata.yml").write_text("[", encoding="utf-8")
    one, two = discover(tmp_path)
    assert one.students == (Student("Ann Lee", sid="7"),) and not one.notices
    assert two.notices[0].startswith("Gradescope's submission_metadata.yml is not valid YAML")
    assert two.notices[1].startswith("Gradescope's submission_2/submission_metadata.yml is not "
                                     "valid YAML")


def entry(late=False, submitted=None):
    return Entry("e", (Student("e"),), (SAMPLES / "carol.py",), late=late, submitted=submitted)


def with_policy(**policy):
    return type("A", (), {"late": LatePolicy(**policy), "max_score": 100.0})()


def test_the_late_policy_takes_points_per_started_day_up_to_its_cap():
    policy = with_policy(due=DUE, per_day=0.1, cap=0.25)
    assert lateness(entry(submitted=DUE - timedelta(minutes=1)), policy) == Lateness(
        False, 0.0, "")
    late = lateness(entry(submitted=DUE + timedelta(hours=1)), policy)
    assert late.late and late.penalty == 10 and "the late policy takes 10 points" in late.notice
    assert lateness(entry(submitted=DUE + timedelta(days=1, seconds=1)), policy).penalty == 20
    assert lateness(entry(submitted=DUE + timedelta(days=9)), policy).penalty == 25


def test_a_canvas_late_flag_takes_the_flagged_penalty_or_asks_a_person():
    assert lateness(entry(late=True), with_policy(flagged=0.05)).penalty == 5
    late = lateness(entry(late=True), with_policy(due=DUE, per_day=0.1))
    assert late.late and late.penalty is None and "decide by hand" in late.notice
    assert lateness(entry(late=True), with_policy()) == Lateness(
        True, 0.0, "Late (marked late by Canvas): no late policy, no points taken")


def test_a_person_decides_a_late_penalty_while_the_files_stay_the_same():
    made = Override("e", "", "", 0.0, "two days, agreed", "tara", "2026-12-13", "F", 15.0)
    policy = with_policy(due=DUE, per_day=0.1)
    late = lateness(entry(late=True), policy, Decision(made, stale=False))
    assert (late.late, late.penalty, late.notice) == (
        True, 15.0, "Late: course staff decided to take 15 points (two days, agreed)")
    assert late.staff_note == ("the late penalty was decided by tara 2026-12-13, in place of "
                               "the policy's none")
    stale = lateness(entry(late=True), policy, Decision(made, stale=True))
    assert stale.penalty is None and "decide by hand" in stale.notice
    assert "not applied" in stale.staff_note and "tara" in stale.staff_note


@pytest.mark.parametrize("table, complaint", [
    ('due = 2026-10-02T23:59:00', "with its time zone"),
    ('per_day = 0.1', "needs the due date-time"),
    ('flagged = 2', "between 0 and 1"),
    ('penalty = 0.1', "unknown keys penalty"),
])
def test_a_bad_late_policy_is_refused_with_the_reason(tmp_path, table, complaint):
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    path = tmp_path / "assignment.toml"
    path.write_text(text + f"\n[late]\n{table}\n", encoding="utf-8")
    with pytest.raises(AssignmentError, match=complaint):
        load_assignment(path)


def test_the_median_of_an_even_class_is_the_mean_of_the_middle_two(assignment):
    rows = [Row(f"s{i}", f"s{i}", total, 100.0, "graded") for i, total in
            enumerate((0.0, 50.0, 100.0, 100.0))]
    assert summarise(rows, assignment)["median"] == 75


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_written_files_get_the_permissions_of_the_umask(tmp_path, umask, mode):
    before = os.umask(umask)
    try:
        write_atomically(tmp_path / "f.txt", "x")
    finally:
        os.umask(before)
    assert stat.S_IMODE((tmp_path / "f.txt").stat().st_mode) == mode
