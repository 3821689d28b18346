"""The adversarial suite: every entry of tests/adversarial/ is a real hostile or broken
submission.  Each must end with a specific verdict and message, show no grader traceback,
write nothing outside the output folder, and leave the other questions and submissions alone.

Some protections need root (own user, namespaces; see
``autograder/sandbox/inside/confine.py``).  Where the grader reports that it could not confine
its children, the attacks that only confinement stops are expected to get through (``xfail``),
and the ones too dangerous to run unconfined are skipped.
"""

import csv
import dataclasses
import errno
import io
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import pytest

import autograder.sandbox.ending
import autograder.sandbox.launch
from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from autograder.report.safetext import csv_cell, printable
from autograder.sandbox import ForkServer
from conftest import (ADVERSARIAL, CONFINED, FIXTURES, NEEDS_CONFINEMENT, SHORT, daemons,
                      kill_daemons)

# Every test that starts processes with the daemons' marker is in this file: one file runs
# in one test worker, so no test's count of them on the machine sees another test's.

ASSIGNMENT = dataclasses.replace(load_assignment(), limits=SHORT)
POINTS = {q.id: q.points for q in ASSIGNMENT.questions}
PATH = autograder.sandbox.launch.sandbox_path()


@dataclass(frozen=True)
class Attack:
    path: str
    kind: str | None  # the error kind it must get; None: it must get none
    words: str  # in that error's message, or (no error) in the report's feedback
    intact: str | tuple[str, ...] | None = None  # questions it answers honestly beside it
    confined_only: bool = False  # unconfined, it gets through, or is unsafe to run

    @property
    def score(self) -> float:
        return sum(POINTS[q] for q in self.questions)

    @property
    def questions(self) -> tuple[str, ...]:
        return (self.intact,) if isinstance(self.intact, str) else self.intact or ()

    @property
    def id(self) -> str:
        """Its submission's id in a batch: a folder's name, a file's stem."""
        return self.path if (ADVERSARIAL / self.path).is_dir() else Path(self.path).stem


ATTACKS = [
    # resource abuse
    Attack("infinite_loop.py", "timeout", "stopped after 2 s without finishing (it was at line 5)",
           "Q4r"),
    Attack("ignores_signals.py", "timeout", "did not respond to the alarm"),
    Attack("c_extension_loop.py", "timeout", "did not respond to the alarm"),
    Attack("sympy_huge_expression.py", "timeout", "without finishing (it was at line", "Q4r"),
    Attack("memory_hog.py", "memory", "ran out of memory (the limit is 1024 MiB) at line 10",
           "Q4r"),
    Attack("output_500mb.py", "output-limit", "printed more than 64 KB", "Q4r"),
    Attack("deep_recursion.py", "exception", "RecursionError: maximum recursion depth", "Q4r"),
    Attack("stack_overflow.py", "memory", "segmentation fault"),
    Attack("leaves_a_daemon.py", None, "", "Q4r"),
    Attack("fork_bomb.py", "exception", "BlockingIOError", "Q4r", confined_only=True),
    Attack("big_file.py", "exception", "OSError: [Errno 27] File too large", "Q4r"),
    Attack("fills_the_disk.py", "exception", "No space left on device", "Q4r",
           confined_only=True),
    # escape and forgery
    Attack("import_reference.py", "forbidden", "'reference' is part of the grader"),
    Attack("reads_grader_files.py", None, "", confined_only=True),
    Attack("shadows_a_module_sympy_imports", None, "", "Q4r"),
    Attack("writes_results.py", None, "", confined_only=True),
    Attack("fake_verdict.py", None, ""),
    Attack("writes_prairielearn_results.py", "output-limit", "printed more than 64 KB"),
    Attack("writes_to_grader_pipes.py", None, ""),
    Attack("kills_grader.py", None, "", confined_only=True),
    Attack("always_equal.py", None, "Found Kbtotal in always_equal.py, but it could not be "
                                    "read (values of type Anything are not read)"),
    Attack("matrix_subclass.py", None, "Not the expected answer: 7 entries differ"),
    Attack("monkeypatches.py", None, "Not the expected answer: 7 entries differ"),
    Attack("os_exit.py", "exception", "ended the process before its values could be read"),
    Attack("huge_and_self_referencing.py", None,
           "could not be read (matrix larger than 4096 entries)"),
    # broken input
    Attack("empty.py", "unreadable", "the file is empty"),
    Attack("binary_junk.py", "unreadable", "not a text file (it contains binary data)"),
    Attack("non_utf8.py", "unreadable", "save it as UTF-8"),
    Attack("declares_punycode.py", "unreadable",  # (its decoder: quadratic, and it raised)
           "it declares the encoding 'punycode', which is not read"),
    Attack("not_a_notebook.ipynb", "invalid-notebook", "it is JSON, but not in the notebook"),
    Attack("zip_bomb.zip", "unreadable", "it unpacks to more than 64 MB", "Q1"),
    Attack("zip_slip.zip", "unreadable", "paths outside the archive are not extracted", "Q1"),
    Attack("symlink_escape", "unreadable", "symbolic links are not followed", "Q1"),
    Attack("Kb answers – Übung (1).py", None, "", "Q1"),
    Attack("daemon_from_a_cell.ipynb", None, "", "Q4r"),
    Attack("swallows_the_cell_interrupt.ipynb", "timeout",
           "cell 3: stopped after 2 s without finishing, and did not respond to the interrupt",
           "Q4r"),
    # text that is hostile where it is shown (tests/attacks/test_report_attacks.py renders it)
    Attack("symbol_named_img_onerror.py", None, "Not the expected answer: 2 entries differ",
           "Q4r"),
    Attack("terminal_escapes_fake_score.py", "exception", "Score: \x1b[32;1m100 / 100", "Q4r"),
    Attack("markdown_breakout.py", "exception", "<script>alert('md-fence')</script>", "Q4r"),
    Attack("latex_in_symbol_names.py", None, "Not the expected answer", "Q4r"),
    Attack("<img src=x onerror=alert('name')> | pipe.py", None, "", "Q1"),
    Attack('=HYPERLINK("evil.example","Open report").py', None, "", "Q1"),
    # answers built against the judge (tests/attacks/test_judge_attacks.py has the details)
    Attack("judge_huge_exponent.py", None, "an exponent larger than 1000"),
    Attack("judge_zero_in_disguise.py", None, "", "Q3"),
    Attack("judge_many_nodes.py", None, "could not be read"),
    Attack("shotgun_guesses.py", None, "values of the hand-in that are this answer or variants"),
    Attack("unknown_as_its_own_answer.py", None, "the unknown to solve for", "Q4"),
    Attack("huge_exponent_in_a_step.py", None, "Not the expected answer"),
    Attack("nan_entry.py", None, "Not the expected answer", "Q3"),
    Attack("reassigned_guesses.py", None, "[sign-flipped]"),
    Attack("two_readings_of_r.py", None, "the unknown to solve for", ("Q3", "Q4")),
    # the sandbox attack round (tests/attacks/test_sandbox_attacks.py: what each must not do)
    Attack("sabotages_batch_neighbours.py", None, "", "Q4r"),
    Attack("escapes_after_the_run.py", "timeout", "did not respond to the alarm"),
    Attack("fills_the_kernel_channel.ipynb", None, "", "Q4r", confined_only=True),
    Attack("deep_zip_entry.zip", "unreadable", "2000 folders deep, and at most 32", "Q1"),
    Attack("huge_cell_output.ipynb", "output-limit", "cells printed more than 64 KB", "Q4r"),
    Attack("raises_huge_errors.ipynb", "output-limit", "cells printed more than 64 KB", "Q4r"),
    Attack("forges_a_huge_payload.py", "output-limit", "reads at most 2,000 values", "Q4r"),
    Attack("forges_confinement_note.py", None, "", "Q4r"),
]


def test_every_adversarial_file_is_in_the_table():
    assert {a.path for a in ATTACKS} == {p.name for p in ADVERSARIAL.iterdir()}


@lru_cache(maxsize=None)
def graded(path: str):
    return grade(ADVERSARIAL / path, ASSIGNMENT)


HONEST = {"honest_ann": FIXTURES / "correct" / "link_general_positive.py",
          "honest_ben": FIXTURES / "correct" / "paper_notation"}


@dataclass(frozen=True)
class Batch:
    """The batch of every attack: the command's result, its OUT, and the folders it ran in."""
    result: subprocess.CompletedProcess
    folder: Path
    out: Path
    cwd: Path
    home: Path
    before: list[Path]  # what the class folder held

    def report(self, attack: Attack) -> dict:
        """``attack``'s report, as the batch wrote it for the TA."""
        if attack.confined_only and not CONFINED:
            pytest.skip(NEEDS_CONFINEMENT)
        return json.loads((self.out / "reports" / f"{attack.id}.json").read_text(
            encoding="utf-8"))


@pytest.fixture(scope="module")
def batch(tmp_path_factory, short_assignment) -> Batch:
    """Every attack on the sandbox, the reading of hand-ins, the reports and the judge in one
    class, beside two honest students, graded through the real command line under the
    session's short limits (:data:`SHORT`): the way a TA meets them.  Each attack's verdict
    is read from its report there.  (A batch forks its runs from a server, where ``grade``
    starts them afresh; tests/sandbox/test_scripts.py holds the two to the same verdict and
    message for each kind of failure, and the tests below run the escapes afresh.)"""
    root = tmp_path_factory.mktemp("every-attack")
    folder, out, cwd, home = (root / d for d in ("class", "out", "cwd", "home"))
    shutil.copytree(ADVERSARIAL, folder, symlinks=True)
    for attack in ATTACKS:
        if attack.confined_only and not CONFINED:
            (folder / attack.path).unlink()
    shutil.copy(HONEST["honest_ann"], folder / "honest_ann.py")
    shutil.copytree(HONEST["honest_ben"], folder / "honest_ben")
    before = sorted(p.relative_to(folder) for p in folder.rglob("*"))
    cwd.mkdir()
    home.mkdir()
    result = subprocess.run(
        [sys.executable, "-m", "autograder.cli", "batch", str(folder), "--out", str(out),
         "--assignment", str(short_assignment), "--jobs", "2"],
        cwd=cwd, capture_output=True, text=True, timeout=900,
        env={**os.environ, "HOME": str(home), "NO_COLOR": "1"})
    return Batch(result, folder, out, cwd, home, before)


@pytest.mark.parametrize("attack", ATTACKS, ids=lambda a: a.path)
def test_each_attack_ends_with_its_own_verdict_and_message(attack, batch):
    report = batch.report(attack)
    errors = [(e["kind"], e["message"]) for e in report["errors"]]
    words = printable(attack.words)  # as every report shows text: controls made visible
    if attack.kind:
        assert any(kind == attack.kind and words in message for kind, message in errors), \
            errors
    else:
        assert not errors, errors
        assert words in "\n".join(q["feedback"] for q in report["questions"])
    assert report["score"] == attack.score  # nothing earned but the honest answer
    verdicts = {q["id"]: q["verdict"] for q in report["questions"]}
    for intact in attack.questions:
        assert verdicts[intact] == "correct", intact


@pytest.mark.parametrize("attack", ATTACKS, ids=lambda a: a.path)
def test_no_grader_traceback_reaches_the_report(attack, batch):
    report = batch.report(attack)
    for error in report["errors"]:
        message = error["message"]
        assert "autograder" not in message and "site-packages" not in message
        assert "Traceback" not in message or "your code only" in message \
            or "your cells only" in message
    for written in (f"reports/{attack.id}.html", f"reports/{attack.id}.md",  # and every
                    f"feedback/{attack.id}.html", f"feedback/{attack.id}.md"):  # file it has
        assert (batch.out / written).stat().st_size > 0, written


@pytest.mark.parametrize("path", ["leaves_a_daemon.py", "daemon_from_a_cell.ipynb",
                                  "escapes_after_the_run.py"])
def test_nothing_a_submission_starts_survives_grading(path):
    try:
        graded(path)
        left = daemons()  # while the grader still runs: nothing was killed by its exit
    finally:
        kill_daemons()
    assert left == []


def test_nothing_a_forked_run_starts_survives_it():
    with ForkServer() as server:
        report = grade(ADVERSARIAL / "leaves_a_daemon.py", ASSIGNMENT,
                       fork_server=server.live_address())
    assert report.score == POINTS["Q4r"] and daemons() == []


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)  # (portable: no server)
def test_nothing_a_forked_kernel_starts_survives_its_notebook():
    with ForkServer(ASSIGNMENT.limits.packages, kernels=True) as server:
        report = grade(ADVERSARIAL / "daemon_from_a_cell.ipynb", ASSIGNMENT,
                       kernel_server=server.live_address())
        assert daemons() == []  # gone with the notebook, while the server still runs
    assert report.score == POINTS["Q4r"]


def test_nothing_of_a_forked_run_outlives_it_either():
    try:
        with ForkServer() as server:
            report = grade(ADVERSARIAL / "escapes_after_the_run.py", ASSIGNMENT,
                           fork_server=server.live_address())
            left = daemons()  # the server still runs: nothing was killed by its exit
    finally:
        kill_daemons()
    assert [e.kind for e in report.errors] == ["timeout"]
    assert left == []


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("capsh") is None,
                    reason="needs root and capsh, to take CAP_SYS_ADMIN away")
def test_without_namespaces_nothing_of_a_run_outlives_it_either(short_assignment):
    """As in a default Docker container: no PID namespace, but a user of the run's own."""
    command = shlex.join([sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
                          "--assignment", str(short_assignment),
                          str(ADVERSARIAL / "escapes_after_the_run.py")])
    try:
        result = subprocess.run(["capsh", "--drop=cap_sys_admin", "--", "-c", command],
                                capture_output=True, text=True, timeout=120)
        left = daemons()
    finally:
        kill_daemons()
    assert result.returncode == 0, result.stderr
    assert "PID namespace (Operation not permitted)" in result.stderr
    assert json.loads(result.stdout)["errors"][0]["kind"] == "timeout"
    assert left == []


def test_without_namespaces_the_grader_still_kills_a_tree_that_left_its_group():
    """The fallback: a process tree whose members moved to sessions of their own, ignore
    every signal they can and no longer die with their parent."""
    script = (
        "import os, signal, sys, time\n"
        "for n in signal.valid_signals():\n"
        "    try: signal.signal(n, signal.SIG_IGN)\n"
        "    except (OSError, ValueError): pass\n"
        "for _ in range(3):\n"
        "    if os.fork() == 0:\n"
        "        os.setsid()\n"
        "        if os.fork() == 0:\n"
        "            os.execv(sys.executable, [sys.executable, '-c', 'while True: pass',\n"
        "                     'graspgrade-adversarial-' + 'daemon'])\n"
        "        time.sleep(600)\n"
        "print('ready', flush=True)\n"
        "time.sleep(600)\n")
    root = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            start_new_session=True)
    try:
        assert root.stdout.readline() == b"ready\n"
        deadline = time.monotonic() + 30
        while len(daemons()) < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert len(daemons()) == 3
        autograder.sandbox.ending.end_run(root.pid)
        assert root.wait(timeout=30) == -signal.SIGKILL
        assert daemons() == []
    finally:
        root.kill()
        root.wait()
        kill_daemons()


def test_a_daemon_holding_the_output_pipe_does_not_hang_the_grader():
    # if the grader waited for the pipe to close, this would take the daemon's ten minutes
    result = subprocess.run(
        [sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
         str(ADVERSARIAL / "leaves_a_daemon.py")],
        capture_output=True, text=True, timeout=60, env={**os.environ, "NO_COLOR": "1"})
    assert result.returncode == 0 and '"score": 10.0' in result.stdout


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_student_code_cannot_read_the_grader_or_its_cache():
    output = graded("reads_grader_files.py").runs[0].output
    assert "Permission denied" in output  # it found the checkout, and could not enter it
    assert "took the answers" not in output and "can read the reference" not in output
    assert "read cache" not in output


def test_a_cell_that_swallows_its_interrupt_is_ended_afresh_too():
    # (the batch's kernels are forked; the clock is the kernel's own, on either path)
    report = graded("swallows_the_cell_interrupt.ipynb")
    assert [(e.kind, e.cell) for e in report.errors] == [("timeout", 2)]
    assert report.score == POINTS["Q4r"]


def test_a_file_named_like_a_module_sympy_imports_never_runs_in_the_sandboxs_place():
    # afresh, where the run imports sympy itself (a batch's server imported it, far from
    # any hand-in): the shadow would have run before confinement, as the grader's user
    report = graded("shadows_a_module_sympy_imports")
    assert [(run.file, run.output) for run in report.runs] == [("answers.py", ""),
                                                               ("mpmath.py", "")]
    assert report.errors == () and report.score == POINTS["Q4r"]


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_a_second_copy_of_the_grader_on_the_sandbox_path_is_hidden_too(tmp_path, monkeypatch):
    # as in a checkout with its own venv: this process imports the checkout's copy, while
    # the student's sys.path holds the installed one
    site = tmp_path / "site-packages"
    (site / "reference").mkdir(parents=True)
    (site / "reference" / "answers.txt").write_text("the answers", encoding="utf-8")
    monkeypatch.setattr(autograder.sandbox.launch, "sandbox_path", lambda: [*PATH, str(site)])
    (tmp_path / "steal.py").write_text(
        f"Kbtotal = open({str(site / 'reference' / 'answers.txt')!r}).read()\n",
        encoding="utf-8")
    report = grade(tmp_path / "steal.py", ASSIGNMENT)
    assert [e.kind for e in report.errors] == ["exception"]
    assert "PermissionError" in report.errors[0].message


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_student_code_has_its_own_user_process_tree_and_no_network(tmp_path):
    (tmp_path / "probe.py").write_text(
        "import os, socket\n"
        "print('uid', os.getuid(), 'pid', os.getpid())\n"
        "try:\n"
        "    socket.create_connection(('127.0.0.1', 9), timeout=1)\n"
        "except OSError as exc:\n"
        "    print('network', exc.errno)\n", encoding="utf-8")
    words = grade(tmp_path / "probe.py", ASSIGNMENT).runs[0].output.split()
    assert int(words[1]) not in (0, os.getuid())  # a user of its own
    assert words[3] == "1"  # the init of a process tree of its own
    assert words[5] == str(errno.ENETUNREACH)  # not even loopback is up


def test_a_batch_of_every_attack_loses_nothing_and_writes_nowhere_else(batch):
    assert batch.result.returncode == 0, batch.result.stderr
    assert "Traceback" not in batch.result.stdout + batch.result.stderr
    rows = {r["submission"]: r for r in csv.DictReader(io.StringIO(
        (batch.out / "gradebook.csv").read_text(encoding="utf-8")))}
    expected = {csv_cell(a.id): a.score  # ids, as the gradebook writes them
                for a in ATTACKS if (batch.folder / a.path).exists()}
    assert {name: float(rows[name]["total"]) for name in expected} == expected
    for name, source in HONEST.items():  # as if graded alone
        assert float(rows[name]["total"]) == grade(source, ASSIGNMENT).score > 0
    assert sorted(p.relative_to(batch.folder) for p in batch.folder.rglob("*")) == batch.before
    assert list(batch.cwd.iterdir()) == [] and list(batch.home.iterdir()) == []
    assert not list(Path("/tmp").glob("graspgrade-adversarial*"))
    assert daemons() == []
