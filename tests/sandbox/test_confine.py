"""Confinement where it cannot all be had: what a grader without root still applies, and the
notice the TA's commands print about the rest."""

import ctypes
import errno
import importlib.util
import json
import os
import resource
import shlex
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from click.testing import CliRunner

import autograder.sandbox.ending
import autograder.sandbox.launch
from autograder.authoring.assignment import load_assignment
from autograder.cli.main import main
from conftest import FIXTURES, SAMPLES

NOBODY = 65534


def load(path):
    spec = importlib.util.spec_from_file_location(f"{path.stem}_under_test", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def in_a_child_as_nobody(job):
    """Run ``job()`` in a forked process that is not root, and return what it returned."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            if os.geteuid() == 0:
                os.setgroups([])
                os.setresgid(NOBODY, NOBODY, NOBODY)
                os.setresuid(NOBODY, NOBODY, NOBODY)
                ctypes.CDLL(None).prctl(4, 1, 0, 0, 0)  # PR_SET_DUMPABLE, as if never root
            os.write(write, json.dumps(job()).encode())
        except BaseException:  # reported to the test, not lost with the child
            import traceback

            os.write(write, json.dumps({"raised": traceback.format_exc()}).encode())
        finally:
            os._exit(0)
    os.close(write)
    os.waitpid(pid, 0)
    with os.fdopen(read) as answer:
        return json.loads(answer.read())


def test_without_root_it_caps_processes_and_says_what_is_missing(monkeypatch):
    confine = load(autograder.sandbox.launch.CONFINE)

    def refuse(flag):  # a kernel without unprivileged user namespaces
        ctypes.set_errno(1)
        return -1

    monkeypatch.setattr(confine._libc, "unshare", refuse)

    def job():
        before = confine._tasks_of(os.getuid())
        gaps = confine.confine([], [], [], [], [], autograder.sandbox.ending.UID_BASE)
        return {"gaps": gaps, "before": before,
                "limit": resource.getrlimit(resource.RLIMIT_NPROC)}

    seen = in_a_child_as_nobody(job)
    assert seen["gaps"] == ["no network, private processes and hidden grader files (the "
                            "grader is not root, and the kernel refuses a user namespace: "
                            "Operation not permitted)"]
    soft, hard = seen["limit"]
    assert soft == hard  # the student cannot raise it again
    assert seen["before"] + confine.MAX_PROCESSES - 2 <= soft <= seen["before"] + \
        confine.MAX_PROCESSES + 2  # (the fork itself may add or end a task)


def test_without_root_a_user_namespace_gives_every_other_layer():
    child = load(autograder.sandbox.launch.HARNESS)
    confine = load(autograder.sandbox.launch.CONFINE)
    config = {"confine": autograder.sandbox.launch.confinement()}
    scratch = Path(tempfile.mkdtemp(prefix="graspgrade-userns-"))
    scratch.chmod(0o711)
    for folder in ("work", "tmp"):
        (scratch / folder).mkdir()
        os.chown(scratch / folder, NOBODY, NOBODY)
    private = config["confine"]["private"][0]  # the temporary folder: always covered

    def job():
        os.chdir(scratch / "work")
        os.environ["TMPDIR"] = str(scratch / "tmp")
        gaps = child.confine(config, confine)
        try:  # (a bytes address: no codec to import, the interpreter being out of reach)
            socket.socket().connect((b"127.0.0.1", 9))
            network = None
        except OSError as exc:
            network = exc.errno
        unmount = ctypes.CDLL(None, use_errno=True).umount2(private.encode(), 0)
        return {"gaps": gaps, "pid": os.getpid(), "network": network,
                "grader": os.path.exists(autograder.sandbox.launch.CONFINE),
                "unmount": [unmount, ctypes.get_errno()], "uid": os.getuid()}

    try:
        seen = in_a_child_as_nobody(job)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    assert "raised" not in seen, seen["raised"]
    if seen["gaps"] and "refuses a user namespace" in seen["gaps"][0]:
        pytest.skip("this kernel refuses unprivileged user namespaces")
    assert seen["gaps"] == [] and seen["uid"] == NOBODY  # the grader's own user, but:
    assert seen["pid"] == 1  # a process tree of its own
    assert seen["network"] == errno.ENETUNREACH  # no network
    assert seen["grader"] is False  # the grader's files out of sight
    assert seen["unmount"] == [-1, errno.EPERM]  # and no way to uncover them


def test_batch_tells_the_ta_what_the_sandbox_could_not_apply(monkeypatch, tmp_path):
    import autograder.cli.course

    monkeypatch.setattr(autograder.cli.course, "confinement_gaps",
                        lambda limits: ("network namespace (Operation not permitted)",))
    folder = tmp_path / "class"
    folder.mkdir()
    (folder / "dave.py").write_bytes((SAMPLES / "dave_paper_notation.py").read_bytes())
    result = CliRunner().invoke(main, ["batch", str(folder), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    assert ("note: student code ran without: network namespace (Operation not permitted). "
            "See docs/threat-model.md.") in result.stderr


def test_grade_notes_the_gaps_exactly_when_there_are_some():
    result = CliRunner().invoke(main, ["grade", str(SAMPLES / "dave_paper_notation.py")])
    gaps = autograder.sandbox.launch.confinement_gaps(load_assignment().limits)
    assert ("note: student code ran without" in result.stderr) == bool(gaps)


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("capsh") is None,
                    reason="needs root and capsh, to take CAP_SYS_ADMIN away")
def test_a_container_without_namespaces_still_grades_and_says_so():
    """As in a default Docker container: root, but no CAP_SYS_ADMIN for unshare or mount."""
    command = shlex.join([sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
                          str(FIXTURES / "correct" / "q2_three_springs.py")])
    result = subprocess.run(["capsh", "--drop=cap_sys_admin", "--", "-c", command],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["questions"][1]["verdict"] == "correct"
    assert "note: student code ran without: mount namespace (Operation not permitted); " \
           "network namespace (Operation not permitted)" in result.stderr
