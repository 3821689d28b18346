"""The sandbox's portable path (macOS, Windows: sandbox/platform.py), tested here on Linux: forced
with GRASPGRADE_PORTABLE=1, in a Python whose Linux pieces are taken away (without_linux.py:
no resource, fcntl, fork, sessions, alarms, UNIX sockets, prctl...), for the grader and for
every process it starts.  It must grade hand-ins as the confined path does, fail one
question at a time as that does, and say what it lacks.  The comparison takes every way a
run fails, every notebook and the course's scripts (a minute on two cores), held to the
corpus's gradings on the confined path; GRASPGRADE_TEST_EVERY_HAND_IN=1 takes every fixture
and sample (about four).
"""

import json
import os
import re
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.authoring.assignment import load_assignment
from autograder.budget import Deadline, OverBudget
from autograder.sandbox import platform as capabilities
from conftest import ADVERSARIAL, EVERY_HAND_IN, FIXTURES, SAMPLES, TESTS

WITHOUT_LINUX = TESTS / "without_linux.py"
GRADE_EACH = TESTS / "grade_each.py"
WEEKS = SAMPLES.parents[1]
LOOPING = {"notebooks/magics_input_loop.ipynb"}
"""Fixtures graded under the short time limits (a loop would otherwise take 60 s), like
these hostile hand-ins:"""
HOSTILE = ("infinite_loop.py", "output_500mb.py")
REPRESENTATIVE = {
    *(f"broken/{name}" for name in ("future_import_late.py", "good_and_bad", "input_call.py",
                                    "raises_after_q1.py", "sys_exit.py", "syntax_error.py")),
    *(f"notebooks/{name}" for name in ("magics_input_loop.ipynb", "q2_raises.ipynb",
                                       "sections_reuse_names.ipynb", "truncated.ipynb")),
    "correct/floats_and_strings.py", "week4/eve_pdf", "week5/chloe.ipynb"}
"""Every way a run fails, every notebook, a script of plain values and the course's scripts and
notebooks with numpy, scipy and matplotlib, and a PDF write-up (the sandbox path decides how
code runs, not how values are judged; a folder of course files is graded below, on the path
chosen unasked)."""


@pytest.fixture(scope="module")
def without_linux(tmp_path_factory):
    """How to start the grader without Linux's pieces: its command's first words, and its
    environment, which makes the sandbox's children start without them too."""
    folder = tmp_path_factory.mktemp("without-linux")
    python = folder / "python"
    python.write_text(f"#!/bin/sh\nexec {shlex.quote(sys.executable)} -I -S "
                      f"{shlex.quote(str(WITHOUT_LINUX))} \"$@\"\n", encoding="utf-8")
    python.chmod(0o755)
    return [sys.executable, str(WITHOUT_LINUX)], {**_unforced(),
                                                  "WITHOUT_LINUX_PYTHON": str(python)}


def _unforced():
    return {k: v for k, v in os.environ.items() if k != capabilities.FORCE_VARIABLE}


@pytest.fixture
def platform_probed_afresh():
    capabilities.this_platform.cache_clear()
    yield
    capabilities.this_platform.cache_clear()


def _jobs(short_assignment):
    """The fixture hand-ins and bundled samples (every one, or the representative ones),
    with the assignment each answers, and the hostile ones."""
    found = [(f"{group}/{entry.name}", entry, "week3")
             for group in ("broken", "correct", "mistakes", "course", "notebooks", "admin")
             for entry in sorted((FIXTURES / group).iterdir())]
    found += [(f"{week}/{entry.name}", entry, week) for week in ("week3", "week4", "week5")
              for entry in sorted((WEEKS / week / "samples").iterdir())]
    assert REPRESENTATIVE <= {name for name, _, _ in found}
    jobs = [[str(entry), str(short_assignment) if name in LOOPING else assignment]
            for name, entry, assignment in found if EVERY_HAND_IN or name in REPRESENTATIVE]
    return jobs + [[str(ADVERSARIAL / name), str(short_assignment)] for name in HOSTILE]


def _grade_each(command, env, jobs_file):
    return subprocess.Popen([*command, str(GRADE_EACH), str(jobs_file)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _reports(process):
    out, err = process.communicate(timeout=600)
    assert process.returncode == 0, err[-3000:]
    lines = [json.loads(line) for line in out.splitlines()]
    for line in lines:
        if not isinstance(line["report"], dict):
            pytest.fail(f"{line['job']}: {line['report']}", pytrace=False)
    return {Path(line["job"][0]).relative_to(FIXTURES.parents[1]).as_posix(): line
            for line in lines}


@pytest.fixture(scope="module")
def both_paths(without_linux, short_assignment, tmp_path_factory, corpus):
    """Every hand-in graded on the portable path (forced, and without Linux's pieces) beside
    its grading on the confined path: the corpus's for the fixtures and samples, the hostile
    ones here, the two paths at once: {hand-in: (confined, portable)}."""
    jobs = _jobs(short_assignment)
    folder = tmp_path_factory.mktemp("jobs")
    (folder / "jobs.json").write_text(json.dumps(jobs), encoding="utf-8")
    (folder / "hostile.json").write_text(json.dumps(
        [job for job in jobs if Path(job[0]).parent == ADVERSARIAL]), encoding="utf-8")
    command, env = without_linux
    confined = _grade_each([sys.executable], _unforced(), folder / "hostile.json")
    portable = _grade_each(command, {**env, capabilities.FORCE_VARIABLE: "1"},
                           folder / "jobs.json")
    confined, portable = _reports(confined), _reports(portable)
    root = FIXTURES.parents[1]
    confined.update({path.relative_to(root).as_posix(): {"report": full.to_json()}
                     for path, _, full, _ in corpus.values()})
    assert portable.keys() <= confined.keys()
    return {name: (confined[name], portable[name]) for name in portable}


def _outcome(report):
    """What a report decides: per question its verdict, score and mistakes; the errors (the
    seconds a limit allowed left out: the corpus grades week 3 with 4 s, the loops here have
    2)."""
    return ({q["id"]: (q["verdict"], q["score"], list(q["mistakes"]))
             for q in report["questions"]}, report["score"],
            [(e["file"], e["kind"], re.sub(r"\b\d+ s\b", "N s", e["message"]))
             for e in report["errors"]])


def test_every_fixture_and_sample_grades_alike_on_both_paths(both_paths):
    assert len(both_paths) >= len(REPRESENTATIVE) + len(HOSTILE)
    differ = {name: (_outcome(c["report"]), _outcome(p["report"]))
              for name, (c, p) in both_paths.items()
              if _outcome(c["report"]) != _outcome(p["report"])}
    assert not differ


def test_the_note_names_what_the_forced_portable_path_lacks(both_paths):
    _, portable = both_paths["tests/fixtures/correct/floats_and_strings.py"]
    assert ("note: student code ran without: a memory limit (this platform has none); a limit "
            "on the size of files written (this platform has none); a CPU-time backstop (this "
            "platform has none); a user of its own (GRASPGRADE_PORTABLE=1); a cap on its "
            "processes (GRASPGRADE_PORTABLE=1); network isolation (GRASPGRADE_PORTABLE=1); a "
            "private process tree (GRASPGRADE_PORTABLE=1); hidden grader files "
            "(GRASPGRADE_PORTABLE=1); dying with the grader (GRASPGRADE_PORTABLE=1); ending "
            "processes that leave its process group (only that group is killed).") \
        in portable["stderr"]


def _portable(both_paths, name):
    report = both_paths[name][1]["report"]
    return {q["id"]: q for q in report["questions"]}, report["errors"]


@pytest.mark.parametrize("name, kind, words, kept", [
    ("tests/fixtures/broken/syntax_error.py", "syntax", "'(' was never closed (line 3", None),
    ("tests/fixtures/broken/raises_after_q1.py", "exception",
     'File "raises_after_q1.py", line 12', "Q1"),
    ("tests/fixtures/broken/sys_exit.py", "exception", "sys.exit(3) at line 10", "Q1"),
    ("tests/fixtures/broken/input_call.py", "exception", "input() is not available", "Q4r"),
    ("tests/adversarial/infinite_loop.py", "timeout", "stopped after 2 s without finishing "
                                                      "(it was at line 5)", "Q4r"),
    ("tests/adversarial/output_500mb.py", "output-limit", "more were dropped", "Q4r"),
])
def test_without_linux_a_failure_costs_only_its_own_file(both_paths, name, kind, words, kept):
    questions, errors = _portable(both_paths, name)
    assert [e["kind"] for e in errors] == [kind]
    assert words in errors[0]["message"] and "autograder/" not in errors[0]["message"]
    if kept:  # what it assigned before it failed is graded
        assert questions[kept]["verdict"] == "correct"


def test_without_linux_one_bad_file_costs_only_its_own_questions(both_paths):
    questions, _ = _portable(both_paths, "tests/fixtures/broken/good_and_bad")
    assert (questions["Q1"]["verdict"], questions["Q3"]["verdict"]) == ("correct", "error")


def test_without_linux_notebooks_run_in_a_kernel_and_fail_one_cell_at_a_time(both_paths):
    questions, errors = _portable(both_paths, "tests/fixtures/notebooks/magics_input_loop.ipynb")
    assert [(e["kind"], e["message"][:7]) for e in errors] == [("exception", "cell 2:"),
                                                                ("timeout", "cell 3:")]
    assert questions["Q4r"]["verdict"] == "correct"
    questions, _ = _portable(both_paths, "tests/fixtures/notebooks/sections_reuse_names.ipynb")
    assert {q["verdict"] for q in questions.values()} == {"correct"}


def test_without_linux_the_path_is_chosen_unasked_and_the_note_says_why(without_linux):
    command, env = without_linux
    done = subprocess.run([*command, "-m", "autograder.cli", "grade", "--format", "json",
                           str(FIXTURES / "course" / "complete")], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    verdicts = {q["id"]: q["verdict"] for q in json.loads(done.stdout)["questions"]}
    assert verdicts == {"Q1": "correct", "Q2": "correct", "Q3": "correct", "Q4": "correct",
                        "Q4r": "correct", "Q5": "missing"}
    assert "a memory limit (this platform has none); " in done.stderr
    assert "; network isolation (not on this platform); " in done.stderr
    assert "GRASPGRADE_PORTABLE" not in done.stderr


# ----------------------------------------------------------------- in this process, forced

def test_the_path_follows_what_the_platform_offers(monkeypatch, platform_probed_afresh):
    monkeypatch.delenv(capabilities.FORCE_VARIABLE, raising=False)
    assert not capabilities.this_platform().portable  # this Linux has every piece
    capabilities.this_platform.cache_clear()
    monkeypatch.delattr(os, "fork")
    monkeypatch.delattr(signal, "setitimer")
    assert capabilities.this_platform().lacks == ("os.fork", "alarms")
    assert capabilities.this_platform().portable
    capabilities.this_platform.cache_clear()
    monkeypatch.undo()
    monkeypatch.setenv(capabilities.FORCE_VARIABLE, "1")
    assert capabilities.this_platform().portable and capabilities.this_platform().forced


def test_a_portable_run_ends_with_every_process_of_its_group(monkeypatch, tmp_path,
                                                            platform_probed_afresh):
    from autograder.sandbox import ForkServer, collect
    from autograder.sandbox.run import run_script

    monkeypatch.setenv(capabilities.FORCE_VARIABLE, "1")
    script = tmp_path / "spawns.py"
    script.write_text("import subprocess, sys\n"
                      "child = subprocess.Popen([sys.executable, '-c', "
                      "'import time; time.sleep(600)'])\n"
                      "print(child.pid)\n", encoding="utf-8")
    with ForkServer() as server:  # a batch's: on the portable path, none is started
        assert server.live_address() is None
    submission = collect(script)
    try:
        run = run_script(submission, "spawns.py", load_assignment().limits)
    finally:
        submission.close()
    assert not run.errors
    pid = int(run.output.split()[0])
    for _ in range(100):
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            break  # gone
        if state in "ZX":
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"process {pid}, started by the run, is still running")


def test_without_alarms_a_deadline_lets_the_work_finish(monkeypatch):
    monkeypatch.delattr(signal, "setitimer")
    with Deadline(0.01):
        time.sleep(0.05)  # not interrupted, and nothing raised


def test_with_alarms_a_deadline_still_interrupts():
    deadline = Deadline(0.05)
    with pytest.raises(OverBudget):
        with deadline:
            while True:
                pass
