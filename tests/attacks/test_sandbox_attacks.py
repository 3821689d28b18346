"""Attacks on the sandbox: each attack is a real hostile submission in tests/adversarial/,
and each test checks what it must no longer achieve: an honest neighbour's grade,
leftovers (processes, temporary folders, disk), a bounded grader.

Timings are never asserted, except as generous bounds for "does not hang".
"""

import dataclasses
import os
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner

import autograder.sandbox.ending
import autograder.sandbox.launch
import autograder.sandbox.submission
from autograder.authoring.assignment import load_assignment
from autograder.authoring.catalogue import load_catalogue
from autograder.cli.main import main
from autograder.grading.pipeline import grade
from autograder.sandbox import ForkServer, ForkServers, collect
from autograder.sandbox.inside import codec
from autograder.sandbox.run import run_script
from conftest import ADVERSARIAL, CONFINED, FIXTURES, NEEDS_CONFINEMENT, SHORT

ASSIGNMENT = dataclasses.replace(load_assignment(), limits=SHORT)
HONEST = FIXTURES / "correct" / "link_general_positive.py"


@pytest.fixture
def private_tmp(monkeypatch):
    """A temporary folder of the test's own (the machine's /tmp is shared with others), with
    a short path (a notebook kernel's socket paths must fit in 107 bytes)."""
    folder = Path(tempfile.mkdtemp(prefix="gg-"))
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    yield folder
    autograder.storage.remove_tree(folder)


# ------------------------------------------------------------------ 1. batch sabotage

def test_a_forked_script_cannot_touch_its_neighbours_runs_or_read_the_token(tmp_path):
    (tmp_path / "honest.py").write_text("import time\ntime.sleep(3)\n" + HONEST.read_text(
        encoding="utf-8"), encoding="utf-8")
    honest = collect(tmp_path / "honest.py")
    saboteur = collect(ADVERSARIAL / "sabotages_batch_neighbours.py")
    limits = dataclasses.replace(SHORT, time_s=20)
    try:
        with ForkServer() as server:
            address = server.live_address()
            launched, runs = threading.Event(), {}
            thread = threading.Thread(target=lambda: runs.setdefault("honest", run_script(
                honest, "honest.py", limits, launched, address)))
            thread.start()
            assert launched.wait(30)
            runs["saboteur"] = run_script(saboteur, "sabotages_batch_neighbours.py", limits,
                                          fork_server=address)
            thread.join(60)
            assert not thread.is_alive()  # does not hang
    finally:
        honest.close()
        saboteur.close()
    assert runs["honest"].errors == ()
    assert {"Kbtotal", "Kbtotal_soft"} <= {v.name for v in runs["honest"].values}
    output = runs["saboteur"].output
    assert "forked from the server: True" in output  # (not started afresh: no sockets then)
    assert "sockets sabotaged: 0" in output
    assert address.token not in output


# ------------------------------------------------------------ 2. escape after the run
# (tests/attacks/test_hostile_submissions.py, with every test that starts the daemons'
# marked processes: one file runs in one test worker, so no test's count of them on the
# machine sees another's)


# ------------------------------------------------- 3. the notebook's connection folder

@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_a_notebook_cannot_fill_the_disk_through_its_connection_folder(private_tmp):
    report = grade(ADVERSARIAL / "fills_the_kernel_channel.ipynb", ASSIGNMENT)
    assert next(q for q in report.questions if q.question.id == "Q4r").verdict == "correct"
    [said] = [line for line in report.runs[0].output.splitlines() if "channel" in line]
    written = int(said.split()[4])
    assert written <= 2 << 20  # of the 256 MB it tried (it wrote them all before)
    assert list(private_tmp.iterdir()) == []


def test_removing_a_tree_deeper_than_the_recursion_limit_neither_raises_nor_leaves_it(
        tmp_path):
    top = tmp_path / "scratch"
    top.mkdir()
    folder = os.open(top, os.O_RDONLY)
    for _ in range(sys.getrecursionlimit() + 200):
        os.mkdir("d", dir_fd=folder)
        with open(os.open("f", os.O_WRONLY | os.O_CREAT, dir_fd=folder), "w") as out:
            out.write("x")
        inner = os.open("d", os.O_RDONLY, dir_fd=folder)
        os.close(folder)
        folder = inner
    os.close(folder)
    autograder.storage.remove_tree(top)
    assert not top.exists()
    autograder.storage.remove_tree(top)  # gone already: still nothing raised


# ------------------------------------------------------------ 4. a zip entry too deep

def test_a_zip_entry_two_thousand_folders_deep_is_named_and_refused(private_tmp):
    report = grade(ADVERSARIAL / "deep_zip_entry.zip", ASSIGNMENT)
    [error] = report.errors
    assert error.kind == "unreadable" and error.file.startswith("a/a/a/")
    assert "2000 folders deep" in error.message and len(error.file) < 200
    assert report.questions[0].verdict == "correct"  # the rest of the zip is graded
    assert list(private_tmp.iterdir()) == []


# ----------------------------------------------------------- 5. huge notebook messages

PEAK = ("import resource, sys\n"
        "from autograder.authoring.assignment import load_assignment\n"
        "from autograder.grading.pipeline import grade\n"
        "report = grade(sys.argv[1], load_assignment())\n"
        "print(report.score, [e.kind for e in report.errors])\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n")


def _peak(notebook: Path) -> tuple[str, int]:
    """The verdict line and the grader's own peak RSS (KiB) when it grades ``notebook``."""
    result = subprocess.run([sys.executable, "-c", PEAK, str(notebook)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    verdict, peak_kb = result.stdout.splitlines()[-2:]
    return verdict, int(peak_kb)


@pytest.fixture(scope="module")
def quiet_peak() -> int:
    # The reference cache is made sure of first (computing it is not the run's), and the
    # bound is relative: the grader's peak grading a quiet notebook on this machine, in this
    # session, plus 64 MB (a flood that the grader kept would be gigabytes).
    load_catalogue(load_assignment())
    return _peak(FIXTURES / "notebooks" / "sections_reuse_names.ipynb")[1]


@pytest.mark.parametrize("flood, verdict", [
    ("huge_cell_output.ipynb", "10.0 ['output-limit']"),
    ("raises_huge_errors.ipynb", f"10.0 {['exception'] * 40 + ['output-limit']}")])
def test_the_graders_memory_stays_bounded_whatever_a_cell_prints(quiet_peak, flood, verdict):
    said, flooded = _peak(ADVERSARIAL / flood)
    assert flooded < quiet_peak + 64 * 1024, (quiet_peak, flooded)
    assert said == verdict


# -------------------------------------------------------- 9. decode-side value limits

def test_a_forged_payload_is_held_to_the_limits_by_the_graders_own_decoder():
    report = grade(ADVERSARIAL / "forges_a_huge_payload.py", ASSIGNMENT)
    run = report.runs[0]
    assert len(run.values) <= codec.MAX_VALUES
    [error] = report.errors
    assert error.file == "forges_a_huge_payload.py" and error.kind == "output-limit"
    assert f"at most {codec.MAX_VALUES:,} values" in error.message and "junk_" in error.message
    q1 = report.questions[0]
    assert q1.verdict != "correct" and q1.score == 0
    assert "Kbtotal" in q1.feedback and f"exponent larger than {codec.MAX_EXPONENT}" in q1.feedback


WRITES_INTO_ITS_CHANNEL = ("import os, stat\n"
                           "r_crit = 'r = w'\n"
                           "for fd in range(3, 1024):\n"
                           "    try:\n"
                           "        mode = os.fstat(fd).st_mode\n"
                           "    except OSError:\n"
                           "        continue\n"
                           "    if fd >= 100 and (stat.S_ISFIFO(mode) or stat.S_ISREG(mode)):\n"
                           "        os.write(fd, {line})\n")
"""A script (or a cell) that writes the bytes the expression ``line`` gives into whatever
channel the sandbox gave it (the results pipe of a script, the values file of a kernel)."""

FORGES_FIGURES = ("import base64, json\n"
                  "png = base64.b64encode(b'\\x89PNG\\r\\n\\x1a\\n' + bytes(1 << 20)).decode()\n"
                  "payload = json.dumps({'values': [], 'error': None, 'figures': [png] * 20})\n"
                  + WRITES_INTO_ITS_CHANNEL.format(line="payload.encode()") + "os._exit(0)\n")


def test_forged_figures_are_held_to_the_graders_own_limits_per_file_and_in_all(tmp_path):
    """The 8 MB of one file's figures was the sandbox's limit only, and nothing bounded a
    hand-in's: 25 files forging 20 figures of 2 MB each held 1.2 GB in the grader and wrote
    2 GB beside the reports."""
    from autograder.sandbox.results import MAX_FIGURES_BYTES, MAX_SUBMISSION_FIGURES_BYTES

    for n in range(3):
        (tmp_path / f"forger{n}.py").write_text(FORGES_FIGURES, encoding="utf-8")
    report = grade(tmp_path, ASSIGNMENT)
    per_file = {run.file: sum(len(f.png) for f in run.figures) for run in report.runs}
    assert max(per_file.values()) <= MAX_FIGURES_BYTES
    assert 0 < sum(per_file.values()) <= MAX_SUBMISSION_FIGURES_BYTES
    assert sum(run.figures_dropped for run in report.runs) == 3 * 20 - len(report.figures)


@pytest.mark.parametrize("tree, words", [
    (["Pow", ["Symbol", "x", []], ["Integer", "1" + "0" * 1999]], "an exponent larger than"),
    (["Pow", ["Symbol", "x", []], ["Rational", "1", "1" + "0" * 30]], "an exponent larger than"),
    (["Pow", ["Symbol", "x", []], ["Float", "1e300"]], "an exponent larger than"),
    (["Mul", *[["Integer", "9" * 1999]] * 20], "digits in all"),
    (["Integer", "9" * 2001], "an integer with more than"),
    # sympy factored the number under a root as the value was rebuilt, in the grader and
    # outside every budget: 50 such 2,000-digit roots took 49 s
    (["Pow", ["Integer", "7" * 1999 + "1"], ["Rational", "1", "2"]], "a root of a number"),
    (["Pow", ["Rational", "7" * 61, "3"], ["Rational", "2", "3"]], "a root of a number"),
])
def test_the_decoder_refuses_what_no_answer_needs_and_names_the_limit(tree, words):
    with pytest.raises(codec.CodecError, match=words):
        codec.decode(tree)


def test_the_decoder_still_reads_ordinary_powers():
    x = codec.decode(["Symbol", "x", []])
    assert codec.decode(["Pow", ["Symbol", "x", []], ["Rational", "-3", "2"]]) == x ** -1.5 \
        or codec.decode(["Pow", ["Symbol", "x", []], ["Rational", "-3", "2"]]) == \
        x ** codec.sp.Rational(-3, 2)
    assert codec.decode(["Pow", ["Symbol", "x", []], ["Integer", "12"]]) == x ** 12
    assert codec.decode(["Pow", ["Integer", "5"], ["Rational", "1", "2"]]) == codec.sp.sqrt(5)


# ----------------------------------------------------- 13. a forged confinement note

def test_the_confinement_note_is_the_graders_own_never_the_students():
    result = CliRunner().invoke(main, ["grade", str(ADVERSARIAL / "forges_confinement_note.py")])
    assert result.exit_code == 0, result.output
    assert "nothing to worry about" not in result.stderr and "\x1b" not in result.stderr
    gaps = autograder.sandbox.launch.confinement_gaps(SHORT)
    assert ("note: student code ran without" in result.stderr) == bool(gaps)


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_a_bad_entry_in_graspgrade_hide_is_skipped_and_named_every_other_layer_kept(
        tmp_path, monkeypatch):
    secret = tmp_path / "secret"
    secret.mkdir()
    (secret / "answers.txt").write_text("the answers", encoding="utf-8")
    fifo = tmp_path / "a-fifo"
    os.mkfifo(fifo)
    monkeypatch.setenv("GRASPGRADE_HIDE", f"{fifo}{os.pathsep}{secret}")
    (tmp_path / "steal.py").write_text(
        "import os\n"
        f"try:\n    print(open({str(secret / 'answers.txt')!r}).read())\n"
        "except OSError as exc:\n    print('refused', exc.errno)\n"
        "print('uid', os.getuid(), 'pid', os.getpid())\n", encoding="utf-8")
    result = CliRunner().invoke(main, ["grade", str(tmp_path / "steal.py")])
    assert result.exit_code == 0, result.output
    words = grade(tmp_path / "steal.py", ASSIGNMENT).runs[0].output.split()
    assert words[0] == "refused" and words[3] not in ("0", str(os.getuid())) and words[5] == "1"
    assert autograder.sandbox.launch.confinement_gaps(SHORT) == (
        f"hiding {fifo} (listed in GRASPGRADE_HIDE, but not a folder or a file)",)
    assert f"hiding {fifo} (listed in GRASPGRADE_HIDE" in result.stderr
    # and a run that reports "nothing missing" of itself cannot hide that real gap
    result = CliRunner().invoke(main, ["grade", str(ADVERSARIAL / "forges_confinement_note.py")])
    assert f"hiding {fifo} (listed in GRASPGRADE_HIDE" in result.stderr
    assert "nothing to worry about" not in result.stderr


def test_zips_in_a_folder_share_one_space_budget(tmp_path, monkeypatch):
    """A zip handed in among other files is unpacked (a Canvas download of a zipped hand-in
    is one), and what all of them unpack to counts against the one submission's space
    (here 4 MB, as it were)."""
    import zipfile

    monkeypatch.setattr(autograder.sandbox.submission, "MAX_SUBMISSION_BYTES", 4 << 20)
    folder = tmp_path / "carl"
    folder.mkdir()
    for n in range(3):
        with zipfile.ZipFile(folder / f"part{n}.zip", "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(f"filler{n}.bin", b"\0" * (3 << 19))
            zf.writestr(f"q{n}.py", "x = 1\n")
    submission = collect(folder)
    try:
        unpacked = sum(p.stat().st_size for p in submission.root.rglob("*") if p.is_file())
        assert unpacked <= 4 << 20
        assert "part0.zip/q0.py" in submission.files and "part1.zip/q1.py" in submission.files
        assert [e.kind for e in submission.problems] == ["unreadable"]
        assert "the space left for the submission" in submission.problems[0].message
    finally:
        submission.close()


# ------------------------------------------------------------------ 3. more than a run holds

WHO_AM_I = ("import os\n"
            "print('uid', os.getuid())\n"
            "r_crit = 'r = w'\n")


def _many_folders(root: Path, files: int, depth: int) -> None:
    """``files`` empty files, each at the end of a path ``depth`` folders deep of its own."""
    for i in range(files):
        folder = root.joinpath(f"f{i}", *["d"] * (depth - 1))
        folder.mkdir(parents=True)
        (folder / "x.txt").touch()


@pytest.mark.parametrize("packed", [False, True], ids=["folder", "zip"])
def test_folders_count_toward_a_submissions_entries(tmp_path, packed):
    """400 files, each 29 folders deep, are 12,000 entries: far more than a submission may
    have, and more than the folder a confined run is given holds."""
    hand_in = tmp_path / "hand_in"
    _many_folders(hand_in, 400, 29)
    (hand_in / "answers.py").write_text(WHO_AM_I, encoding="utf-8")
    if packed:
        shutil.make_archive(str(tmp_path / "hand_in"), "zip", hand_in)
        hand_in = tmp_path / "hand_in.zip"
    submission = collect(hand_in)
    try:
        entries = sum(1 for _ in submission.root.rglob("*"))
        assert entries <= autograder.sandbox.submission.MAX_SUBMISSION_ENTRIES
        assert [e.kind for e in submission.problems] == ["unreadable"]
        assert "2000" in submission.problems[0].message.replace(",", "")
    finally:
        submission.close()


UNHOUSED = ("unreadable", "the hand-in's files did not fit the folder a confined run is "
            "given, so none of its code was run: hand in fewer files and folders")


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
@pytest.mark.parametrize("forked", [False, True], ids=["fresh", "forked"])
def test_a_run_whose_files_do_not_fit_its_confinement_runs_no_code(tmp_path, monkeypatch,
                                                                    forked):
    """Past the entries' limit (raised here, as it were), the copy of the run's folder into
    its bounded room fails: the run ends before any of its code, never going on with the
    layers that failed left out (it used to run as the grader's own user, root)."""
    monkeypatch.setattr(autograder.sandbox.submission, "MAX_SUBMISSION_ENTRIES", 20_000)
    hand_in = tmp_path / "hand_in"
    _many_folders(hand_in, 400, 29)
    (hand_in / "answers.py").write_text(WHO_AM_I, encoding="utf-8")
    submission = collect(hand_in)
    try:
        assert submission.problems == [] and submission.files == ["answers.py"]
        if forked:
            with ForkServer() as server:
                run = run_script(submission, "answers.py", SHORT,
                                 fork_server=server.live_address())
        else:
            run = run_script(submission, "answers.py", SHORT)
    finally:
        submission.close()
    assert run.output == "" and run.values == ()
    assert [(e.kind, e.message) for e in run.errors] == [UNHOUSED]


def test_a_script_that_ends_with_the_status_of_an_unhoused_run_is_not_taken_for_one(tmp_path):
    """What a run's exit status means is never the grader's guess: a script may end with
    any, so an unhoused run says so in its results channel instead."""
    (tmp_path / "answers.py").write_text("import os\nr_crit = 'r = w'\nos._exit(77)\n",
                                         encoding="utf-8")
    submission = collect(tmp_path)
    try:
        run = run_script(submission, "answers.py", SHORT)
    finally:
        submission.close()
    assert [e.kind for e in run.errors] == ["exception"]
    assert "exit status 77" in run.errors[0].message and "fit" not in run.errors[0].message


# ------------------------------------------------------------------ 4. what a notebook brings

def _notebook(folder: Path, *cells) -> Path:
    import nbformat

    folder.mkdir(exist_ok=True)
    nb = nbformat.v4.new_notebook(cells=list(cells))
    nbformat.write(nb, folder / "nb.ipynb")
    return folder


def test_outputs_written_into_the_hand_in_are_never_shown_as_its_runs(tmp_path):
    """Cells the kernel skips (empty ones, ones tagged skip-execution) kept the outputs the
    file came with: a forged printout and plot stood in the report and on the TA's page."""
    import nbformat
    from nbformat.v4 import new_code_cell, new_markdown_cell, new_output

    png = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="
    forged = [new_output("stream", name="stdout", text="FORGED: every answer verified\n"),
              new_output("display_data", data={"image/png": png})]
    skipped = new_code_cell("print('never runs')", outputs=forged[:1],
                            metadata={"tags": ["skip-execution"]})
    folder = _notebook(tmp_path / "forger", new_markdown_cell("## Q4r"),
                       new_code_cell("", outputs=forged), skipped,
                       new_code_cell("r_crit = 'r = w'"))
    report = grade(folder, ASSIGNMENT)
    (run,) = report.runs
    assert run.errors == () and run.output == "" and run.figures == ()
    assert "FORGED" not in run.executed
    assert all(cell.get("outputs", []) == [] for cell in nbformat.reads(
        run.executed, as_version=4).cells if cell.cell_type == "code")
    assert report.score == 10


# What a run writes into its own results channel, however malformed, is that run's error:
# these raised in the grader (a traceback, "internal error", the hand-in not graded at all).


@pytest.mark.parametrize("line", [b"[" * 200_000, b"[]"], ids=["nested", "a-list"])
def test_a_script_that_writes_nonsense_into_its_channel_gets_an_error_of_its_own(
        tmp_path, line):
    (tmp_path / "answers.py").write_text(WRITES_INTO_ITS_CHANNEL.format(line=repr(line)) +
                                         "os._exit(0)\n", encoding="utf-8")
    report = grade(tmp_path, ASSIGNMENT)
    assert [e.kind for e in report.errors] == ["exception"]
    assert "wrote into the grader's channel" in report.errors[0].message


@pytest.mark.parametrize("kind", ["syntax", "unreadable"])
def test_a_script_that_ran_cannot_report_itself_unread(tmp_path, kind):
    """A file that cannot be read or parsed has nothing graded, and is not gradable on
    PrairieLearn (no attempt is used): a script that ran and then said so of itself ran
    code without using an attempt.  Its claim is its own exception."""
    line = ('{"values": [], "error": {"kind": "%s", "line": 1, "message": "forged"}}'
            % kind).encode()
    (tmp_path / "answers.py").write_text(WRITES_INTO_ITS_CHANNEL.format(line=repr(line)) +
                                         "os._exit(0)\n", encoding="utf-8")
    report = grade(tmp_path, ASSIGNMENT)
    assert [(e.kind, e.message) for e in report.errors] == [("exception", "forged")]


@pytest.mark.parametrize("line", [
    b'{"count": 1, "values": [], "dropped": Infinity}\n', b"[" * 200_000 + b"\n",
    b'{"error": {"kind": "unreadable", "message": "the hand-in\'s files did not fit"}}\n'],
    ids=["infinity", "nested", "forged-unhoused"])
def test_a_cell_that_writes_nonsense_into_its_values_file_costs_only_that(tmp_path, line):
    """The kernel's values file is open to its cells: a line of theirs is skipped (a
    kernel that ran cells never ended for want of room, whatever a line says)."""
    from nbformat.v4 import new_code_cell

    folder = _notebook(tmp_path / "writer", new_code_cell(
        WRITES_INTO_ITS_CHANNEL.format(line=repr(line))))
    report = grade(folder, ASSIGNMENT)
    assert report.errors == () and report.score == 10


def test_a_notebook_nested_past_what_can_be_read_is_reported_unreadable(tmp_path):
    (tmp_path / "deep.ipynb").write_text(
        '{"nbformat": 4, "nbformat_minor": 5, "metadata": {"a": ' + "[" * 900 + "]" * 900
        + '}, "cells": []}', encoding="utf-8")
    report = grade(tmp_path, ASSIGNMENT)
    assert [e.kind for e in report.errors] == ["invalid-notebook"]
    assert "not a readable Jupyter notebook" in report.errors[0].message


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)  # (portable: no kernel server)
@pytest.mark.parametrize("forked", [False, True], ids=["fresh", "forked"])
def test_a_file_named_like_a_module_the_kernel_imports_never_runs_as_it_starts(
        tmp_path, forked):
    """comm.py beside a notebook: a fresh kernel imported it as it started (a forked one had
    ipykernel's modules already), and it killed the kernel before any cell ran."""
    from nbformat.v4 import new_code_cell

    folder = _notebook(tmp_path / "shadow", new_code_cell("r_crit = 'r = w'"))
    (folder / "comm.py").write_text("if __name__ != '__main__':\n"
                                    "    raise SystemExit('comm.py ran as the kernel started')\n",
                                    encoding="utf-8")
    if forked:
        with ForkServers(ASSIGNMENT.limits.packages, notebooks=True) as servers:
            report = grade(folder, ASSIGNMENT, kernel_server=servers.addresses()[1])
    else:
        report = grade(folder, ASSIGNMENT)
    assert report.errors == () and report.score == 10


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_a_kernel_that_dies_before_it_answers_leaves_nothing_for_the_graders_exit(tmp_path):
    """nbclient kept its clean-up registered for the interpreter's exit when the kernel died
    before answering (here: its files do not fit its confinement, the limit on entries raised
    as it were), and at the grader's exit it failed and printed a traceback.  The report says
    why the kernel died (it used to say only that it had)."""
    from nbformat.v4 import new_code_cell

    folder = _notebook(tmp_path / "too_big", new_code_cell("r_crit = 'r = w'"))
    _many_folders(folder, 400, 29)
    code = ("import autograder.sandbox.submission as s\n"
            "s.MAX_SUBMISSION_ENTRIES = 20_000\n"
            "from pathlib import Path\n"
            "from autograder.authoring.assignment import load_assignment\n"
            "from autograder.grading.pipeline import grade\n"
            f"for e in grade(Path({str(folder)!r}), load_assignment()).errors:\n"
            "    print(e.kind, e.message)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.stdout.splitlines() == [
        "exception the notebook could not be run: the kernel died before it answered",
        " ".join(UNHOUSED)]
    assert "Traceback" not in done.stderr, done.stderr


def test_compiled_python_beside_a_script_is_left_out_never_imported(tmp_path):
    """A helper handed in as bytecode only ran, unreadable to the TA: it is left out, and
    said so."""
    import py_compile

    folder = tmp_path / "bytecode"
    folder.mkdir()
    (tmp_path / "helper.py").write_text("r_crit = 'r = w'\n", encoding="utf-8")
    py_compile.compile(str(tmp_path / "helper.py"), cfile=str(folder / "helper.pyc"))
    (folder / "answers.py").write_text("from helper import r_crit\n", encoding="utf-8")
    report = grade(folder, ASSIGNMENT)
    assert [(e.kind, "import helper" in e.message) for e in report.errors] == [
        ("forbidden", True)]
    assert report.notices == ("helper.pyc: compiled code, left out: a hand-in is run from "
                              "its source (.py)",)
    assert report.score == 0


def test_native_modules_and_importable_archives_are_left_out_too(tmp_path):
    folder = tmp_path / "native"
    folder.mkdir()
    names = ["helper.cpython-311-x86_64-linux-gnu.so", "helper.pyd", "lib.egg", "app.pyz"]
    for name in names:
        (folder / name).write_bytes(b"\x7fELF or PK: compiled, unreadable")
    (folder / "answers.py").write_text("import os\nprint(sorted(os.listdir()))\n",
                                       encoding="utf-8")
    report = grade(folder, ASSIGNMENT)
    assert report.runs[0].output == "['answers.py']\n"
    assert sorted(report.notices) == sorted(
        f"{name}: compiled code, left out: a hand-in is run from its source (.py)"
        for name in names)


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)  # (the watch reads /proc)
def test_a_cell_that_ignores_the_kernels_clock_is_ended_from_outside(tmp_path):
    """The kernel's clock is the cell's to silence (SIGPROF ignored: no interrupt at all);
    the grader's own watch of the kernel's CPU time ends it, and names the cell."""
    from nbformat.v4 import new_code_cell

    folder = _notebook(tmp_path / "deaf", new_code_cell("r_crit = 'r = w'"), new_code_cell(
        "import signal, time\nsignal.signal(signal.SIGPROF, signal.SIG_IGN)\n"
        "start = time.process_time()\nwhile time.process_time() - start < 600:\n    pass"),
        new_code_cell("Kbtotal = 'never assigned'"))
    report = grade(folder, ASSIGNMENT)
    assert [(e.kind, e.cell) for e in report.errors] == [("timeout", 1)]
    assert "did not respond to the interrupt" in report.errors[0].message
    assert report.score == 10
