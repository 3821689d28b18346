"""What an LMS download says besides the files: students, ids, late flags, resubmissions."""

import os
import stat
from datetime import datetime, timedelta, timezone

import pytest

from autograder.authoring.assignment import AssignmentError, LatePolicy, load_assignment
from autograder.course.batch import Lateness, lateness
from autograder.course.downloads import Entry, Student, discover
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
