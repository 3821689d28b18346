"""Whole submissions through run → bind → judge → score, from the fixture files."""

import dataclasses
import zipfile
from functools import lru_cache
from pathlib import Path

import pytest

from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from conftest import FIXTURES, SHORT


@lru_cache(maxsize=None)
def graded(relative: str):
    assignment = dataclasses.replace(load_assignment(), limits=SHORT)
    return grade(FIXTURES / relative, assignment)


@pytest.fixture(scope="module")
def judged(revealed):
    """A fixture's report (revealed) from the run's corpus, which runs each hand-in once,
    forked as a batch runs it: what these tests of reading and judging ask of.  The tests of
    a run's failures grade afresh, as ``grade`` does, and compare the two ways below."""
    return lambda relative: revealed(Path(relative).name)


def question(report, qid):
    return next(q for q in report.questions if q.question.id == qid)


def verdicts(report):
    return {q.question.id: q.verdict for q in report.questions}


# ------------------------------------------------------------------ correct, in many styles

@pytest.mark.parametrize("relative, answered", [
    ("correct/link_general_positive.py", ["Q1", "Q2", "Q3", "Q4", "Q4r", "Q5"]),
    ("correct/paper_notation", ["Q1", "Q2", "Q3", "Q4", "Q4r"]),
    ("correct/floats_and_strings.py", ["Q1", "Q4r", "Q5"]),
    ("correct/q2_three_springs.py", ["Q2"]),
    ("correct/helper_module", ["Q3", "Q4", "Q4r"]),
])
def test_correct_answers_in_every_style_get_full_marks(relative, answered, judged):
    report = judged(relative)
    assert {q: v for q, v in verdicts(report).items() if v != "missing"} == \
        {q: "correct" for q in answered}
    assert not report.errors


def test_the_report_says_how_an_answer_was_read(judged):
    report = judged("correct/paper_notation")
    q4 = question(report, "Q4")
    assert q4.reading == {"R": "r", "f": "fn", "r": "w"}
    assert "read R as r, f as fn, r as w" in q4.feedback
    assert "the special case link = 1" in q4.feedback
    assert q4.source.file == "Kj_paper.py" and q4.source.name == "Kj_roll"
    floats = question(judged("correct/floats_and_strings.py"), "Q1")
    assert "floats" in floats.feedback


# ------------------------------------------------------------------ every mistake code

@pytest.mark.parametrize("relative, qid, codes", [
    ("mistakes/one_finger.py", "Q1", {"one-finger"}),
    ("mistakes/one_finger.py", "Q3", {"one-finger"}),
    ("mistakes/paper_typo.py", "Q1", {"paper-typo"}),
    ("mistakes/geometric_mistakes.py", "Q3", {"transposed-deltaA"}),   # (which is -Kj too)
    ("mistakes/geometric_mistakes.py", "Q4", {"rolling-sign"}),
    ("mistakes/geometric_mistakes.py", "Q4r", {"rolling-sign"}),
    ("mistakes/hard_contact_q2.py", "Q2", {"hard-contact-H"}),
    ("mistakes/kq_for_joints.py", "Q2", {"symbol-substitution"}),
    ("mistakes/no_tip_compliance.py", "Q2", {"no-tip-compliance"}),
    ("mistakes/structural.py", "Q1", {"twist-order"}),
    ("mistakes/structural.py", "Q3", {"scaled"}),
    ("mistakes/numeric_values.py", "Q1", {"numeric-values"}),
])
def test_each_mistake_is_named(relative, qid, codes, judged):
    assert set(question(judged(relative), qid).mistakes) == codes


def test_mistakes_come_with_their_sentence_and_details(judged):
    q2 = question(judged("mistakes/kq_for_joints.py"), "Q2")
    assert "kq stands where ka belongs" in q2.feedback
    assert "[symbol-substitution] A symbol stands where another belongs" in q2.feedback
    q3 = question(graded("mistakes/structural.py"), "Q3")
    assert "the factor is" not in q3.feedback  # it would give the expected entries away
    assert "the factor is 2" in question(judged("mistakes/structural.py"), "Q3").feedback
    typo = question(judged("mistakes/paper_typo.py"), "Q1")
    assert "(1,3) and (4,6) must be 0" in typo.feedback


def test_transposed_is_named_where_the_answer_is_not_symmetric():
    assignment = load_assignment(FIXTURES / "nonsymmetric" / "assignment.toml")
    report = grade(FIXTURES / "mistakes" / "transposed_map.py", assignment)
    assert report.questions[0].mistakes == ("transposed",)


def test_partial_credit_follows_the_assignment_rules(judged):
    report = judged("mistakes/structural.py")
    assert question(report, "Q1").verdict == "partial" and question(report, "Q1").score == 10
    assert question(report, "Q3").score == 6.25  # scaled earns a quarter of 25
    assert question(judged("mistakes/one_finger.py"), "Q1").score == 0


def test_a_missing_tip_compliance_crash_is_explained_on_q2(judged):
    q2 = question(judged("mistakes/no_tip_compliance.py"), "Q2")
    assert q2.verdict == "error"
    assert "NonInvertibleMatrixError" in q2.errors[0].message
    assert "Ctip is needed" in q2.feedback


# ------------------------------------------------------------------ every failure of a run

@pytest.mark.parametrize("relative, kind, words", [
    ("broken/syntax_error.py", "syntax", "'(' was never closed (line 3"),
    ("broken/future_import_late.py", "syntax", "from __future__ imports must occur at the"),
    ("broken/raises_after_q1.py", "exception", 'File "raises_after_q1.py", line 12'),
    ("broken/sys_exit.py", "exception", "sys.exit(3) at line 10"),
    ("broken/input_call.py", "exception", "input() is not available while grading"),
])
def test_each_failure_gets_a_specific_message(relative, kind, words):
    # the hostile ones are in tests/adversarial (tests/attacks/test_hostile_submissions.py)
    report = graded(relative)
    assert [e.kind for e in report.errors] == [kind]
    assert words in report.errors[0].message
    assert "autograder/" not in report.errors[0].message  # no grader frames
    if kind == "syntax":  # Python runs nothing of such a file, and nothing of it is graded
        assert report.score == 0


@pytest.mark.parametrize("relative, qid", [
    ("broken/raises_after_q1.py", "Q1"),
    ("broken/sys_exit.py", "Q1"),
    ("broken/input_call.py", "Q4r"),
])
def test_values_assigned_before_a_failure_are_still_graded(relative, qid):
    assert question(graded(relative), qid).verdict == "correct"


def test_one_bad_file_costs_only_its_own_questions():
    report = graded("broken/good_and_bad")
    assert question(report, "Q1").verdict == "correct"
    assert question(report, "Q3").verdict == "error"
    assert question(report, "Q3").errors[0].file == "Kj.py"
    assert question(report, "Q2").verdict == "missing"


# ------------------------------------------------------------------ submission shapes

def test_a_zip_submission_is_graded_like_its_folder(tmp_path):
    archive = tmp_path / "student.zip"
    with zipfile.ZipFile(archive, "w") as zf:
        for file in (FIXTURES / "correct" / "paper_notation").iterdir():
            zf.write(file, f"week3/{file.name}")
        zf.writestr("../escape.py", "Kbtotal = 1\n")
    report = grade(archive, load_assignment())
    assert verdicts(report)["Q4"] == "correct"
    assert any("outside the archive" in e.message for e in report.errors)
    assert not (tmp_path / "escape.py").exists()


def test_a_broken_zip_is_reported(tmp_path):
    archive = tmp_path / "broken.zip"
    archive.write_bytes(b"PK\x03\x04 this is not really a zip")
    report = grade(archive, load_assignment())
    assert [e.kind for e in report.errors] == ["unreadable"]
    assert "not a readable zip" in report.errors[0].message


def test_a_folder_without_python_files_is_reported(tmp_path):
    (tmp_path / "notes.txt").write_text("I did it on paper", encoding="utf-8")
    report = grade(tmp_path, load_assignment())
    assert report.errors[0].message == ("no Python files (.py), notebooks (.ipynb) or "
                                        "write-ups (.md, .pdf) were found")


# ------------------------------------------------------------------ the batch fork server

@pytest.fixture(scope="module")
def fork_server():
    from autograder.sandbox import ForkServer

    with ForkServer() as server:
        yield server


@pytest.mark.parametrize("relative", [
    "fixtures/broken/syntax_error.py", "fixtures/broken/raises_after_q1.py",
    "adversarial/infinite_loop.py", "adversarial/memory_hog.py", "fixtures/broken/input_call.py",
    "adversarial/output_500mb.py", "adversarial/import_reference.py",
    "adversarial/fork_bomb.py", "adversarial/deep_recursion.py",
    "fixtures/correct/link_general_positive.py",
])
def test_forked_runs_judge_and_fail_exactly_like_fresh_ones(relative, fork_server):
    assignment = dataclasses.replace(load_assignment(), limits=SHORT)
    forked = grade(FIXTURES.parent / relative, assignment, fork_server=fork_server.live_address())
    fresh = grade(FIXTURES.parent / relative, assignment)
    assert forked.score == fresh.score
    assert [(e.kind, e.message) for e in forked.errors] == \
        [(e.kind, e.message) for e in fresh.errors]


WEEK4 = Path(__file__).parents[2] / "assignment" / "week4" / "assignment.toml"


@pytest.fixture(scope="module")
def week4_fork_server():
    """A scripts' fork server for week 4, whose code may import numpy, scipy, matplotlib and
    mpl_toolkits: the server has them imported, pyplot and ``scipy.spatial`` too."""
    from autograder.sandbox import ForkServer

    with ForkServer(load_assignment(WEEK4).limits.packages) as server:
        yield server


PRELOADED = "import sys\nprint('before:', 'matplotlib.pyplot' in sys.modules)\n"
PLOTS = "import matplotlib.pyplot as plt\nplt.plot([0, 1], [1, 0])\nplt.show()\n"


@pytest.mark.parametrize("code, refused", [
    (PRELOADED + PLOTS, None),
    (PRELOADED + "import matplotlib\nmatplotlib.pyplot.plot([0, 1])\nmatplotlib.pyplot.show()\n",
     None),  # (a submodule preloaded is its package's attribute, on both paths)
    (PRELOADED + PLOTS + "import PIL.Image\n", "PIL"),  # pyplot has imported PIL
    (PRELOADED + "import importlib\nimportlib.import_module('kiwisolver')\n", "kiwisolver"),
    (PRELOADED + "from dateutil import tz\n", "dateutil"),
    (PRELOADED + "import sys\ndel sys.meta_path[:2]\nimport PIL\n", "PIL"),
])
def test_a_run_forked_or_fresh_has_the_same_modules_and_may_import_the_same(
        code, refused, week4_fork_server, tmp_path):
    """A run has week 4's packages imported before its code (pyplot with them), forked
    from the server or started afresh, and with them packages the course does not declare
    (PIL, kiwisolver, dateutil: matplotlib's own), which stay refused with the same words,
    however they are asked for; the plots are kept on both paths."""
    from conftest import run_once

    (tmp_path / "explore.py").write_text(code, encoding="utf-8")
    assignment = load_assignment(WEEK4)
    forked, fresh = (run_once(tmp_path / "explore.py", assignment, servers).runs[0]
                     for servers in ((week4_fork_server.live_address(), None), (None, None)))
    for run in (forked, fresh):
        assert "before: True" in run.output
        assert len(run.figures) == (1 if "show()" in code else 0)
        assert [e.kind for e in run.errors] == (["forbidden"] if refused else [])
        assert all(f"UndeclaredImport: import {refused}: a hand-in of this assignment may use"
                   in e.message and "<frozen" not in e.message for e in run.errors)
    assert [e.message for e in forked.errors] == [e.message for e in fresh.errors]


def test_the_fork_server_refuses_requests_without_its_token(fork_server):
    import os
    import socket

    from autograder.sandbox.forking import ForkedChild, ForkServerAddress

    forged = ForkServerAddress(fork_server.address.socket, "0" * 64)
    out_r, out_w = os.pipe()
    res_r, res_w = os.pipe()
    with pytest.raises((ValueError, OSError)):  # the server hangs up without a pid
        ForkedChild(forged, {"file": "x.py"}, out_w, res_w)
    for fd in (out_r, out_w, res_r, res_w):
        os.close(fd)
    assert fork_server.live_address() == fork_server.address  # and it is still running
    probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    probe.connect(fork_server.address.socket)
    probe.close()


def test_the_cpu_time_of_a_forked_run_is_counted_however_short(fork_server, tmp_path):
    """A forked run is the server's child, not this process's: its CPU time is counted in
    FORKED_CPU (what a batch holds a submission to), a run shorter than a sample too."""
    from autograder.sandbox import FORKED_CPU

    (tmp_path / "busy.py").write_text(
        "import time\nwhile time.process_time() < 0.15:\n    pass\n", encoding="utf-8")
    before = FORKED_CPU.total()
    grade(tmp_path / "busy.py", dataclasses.replace(load_assignment(), limits=SHORT),
          fork_server=fork_server.live_address())
    assert FORKED_CPU.total() - before >= 0.15


def test_the_cpu_time_of_a_child_that_a_living_thread_started_is_counted(tmp_path):
    """/proc lists a process's children per thread that started them: a child started from a
    thread that stays alive is no child of the main thread, and a notebook cell that hid its
    work that way went uncounted in its submission's budget."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from autograder.sandbox import tree_cpu_s

    busy = "import time\nwhile time.process_time() < 0.5:\n    pass\ntime.sleep(600)"
    (tmp_path / "hides.py").write_text(
        "import subprocess, sys, threading, time\n"
        "def start():\n"
        f"    subprocess.Popen([sys.executable, '-c', {busy!r}])\n"
        "    time.sleep(600)\n"
        "threading.Thread(target=start).start()\n"
        "time.sleep(600)\n", encoding="utf-8")
    process = subprocess.Popen([sys.executable, str(tmp_path / "hides.py")],
                               start_new_session=True)
    try:
        backstop = time.monotonic() + 30  # (the child needs 0.5 s of CPU, however long)
        while tree_cpu_s(process.pid) < 0.5 and time.monotonic() < backstop:
            time.sleep(0.1)
        assert tree_cpu_s(process.pid) >= 0.5
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
