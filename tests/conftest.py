"""Shared test setup: a private reference cache, and paths to the fixture submissions."""

import atexit
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

import pytest

# Every test run builds its own reference cache, so a stale one on the machine cannot hide a
# bug; it goes when the run ends.  Under pytest-xdist the run is the controller's: it loads
# this file before it starts its workers, which inherit its environment and share its cache
# (written atomically, so two workers building one assignment's answers at once is safe),
# instead of building every assignment's answers once per worker.
_RUN_CACHE = "GRASPGRADE_TEST_RUN_CACHE"
if os.environ.get("PYTEST_XDIST_WORKER") and os.path.isdir(os.environ.get(_RUN_CACHE, "")):
    os.environ["GRASPGRADE_CACHE"] = os.environ[_RUN_CACHE]
else:
    os.environ["GRASPGRADE_CACHE"] = os.environ[_RUN_CACHE] = tempfile.mkdtemp(
        prefix="graspgrade-test-cache-")
    atexit.register(shutil.rmtree, os.environ["GRASPGRADE_CACHE"], ignore_errors=True)


def pytest_xdist_auto_num_workers(config):
    """``-n auto``: one test worker more than there are cores.  About a quarter of the
    suite's time is waiting (a kernel starting, a sleeping attack meeting its wall-clock
    backstop, a command in a subprocess), which one more worker fills: on two cores, side by
    side, three workers took 548 s and two 587 s (and, earlier, 498 s against 531 s); four
    gain nothing more (781 s against three's 760 s, back to back on a busier machine)."""
    from autograder.grading.pipeline import default_jobs

    return default_jobs() + 1


TESTS = Path(__file__).parent
FIXTURES = TESTS / "fixtures"
ADVERSARIAL = Path(__file__).parent / "adversarial"
SAMPLES = Path(__file__).parent.parent / "assignment" / "week3" / "samples"

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
"""Headless Chromium, where the machine has it: tests that open pages in it skip without."""


def chromium_dom(page: Path, profile: Path) -> str:
    """The DOM of the HTML file ``page`` once headless Chromium has loaded it (scripts the
    page may run have run), with a fresh browser profile in the folder ``profile``."""
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", f"--user-data-dir={profile}",
         "--virtual-time-budget=2000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120)
    assert "<html" in result.stdout, result.stderr[-2000:]
    return result.stdout


def _short_limits():
    from autograder.authoring.assignment import Limits

    return Limits(time_s=2, memory_mb=1024, output_kb=64, notebook_s=30)


SHORT = _short_limits()
"""Limits short enough for a hanging hostile submission: a loop is stopped after 2 s of CPU
(the honest answers beside it take a fraction of that), one that sleeps at the wall-clock
backstop of 20 s."""


def _unconfined() -> tuple[str, ...]:
    """What the grader says it could not confine here (nothing, as root with namespaces)."""
    from autograder.sandbox import confinement_gaps

    return confinement_gaps(SHORT)


CONFINED = not _unconfined()
NEEDS_CONFINEMENT = "stopped only by confinement, which this grader reports it could not apply"
DAEMON_MARKER = b"graspgrade-adversarial-daemon"


def daemons() -> list[int]:
    """Processes anywhere on the machine that carry the adversarial daemons' marker."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and DAEMON_MARKER in (entry / "cmdline").read_bytes():
                found.append(int(entry.name))
        except OSError:
            continue
    return found


def kill_daemons() -> None:
    """Whatever a failed test left running goes, so one failure does not load the others."""
    import signal

    for pid in daemons():
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


# The fixtures are student submissions, some hostile: they are run in the sandbox by the
# tests, never imported by pytest's doctest collection.
collect_ignore = ["fixtures", "adversarial"]


@pytest.fixture(scope="session")
def assignment():
    from autograder.authoring.assignment import load_assignment

    return load_assignment()


@pytest.fixture(scope="session")
def short_assignment(tmp_path_factory):
    """The week-3 assignment.toml with the limits of :data:`SHORT`, for the commands that
    read an assignment file (a batch of hanging submissions)."""
    folder = tmp_path_factory.mktemp("assignment")
    text = (SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
    for line, value in (("time_limit = 60 ", SHORT.time_s),
                        ("notebook_time_limit = 300", SHORT.notebook_s),
                        ("memory_limit_mb = 2048", SHORT.memory_mb),
                        ("output_limit_kb = 1024", SHORT.output_kb)):
        assert line in text, line
        text = text.replace(line, f"{line.split('=')[0]}= {value:g} ")
    path = folder / "assignment.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def expected(assignment):
    from autograder.authoring.catalogue import load_catalogue

    return load_catalogue(assignment)


def reference_table(assignment, catalogue, **options):
    """The full grader's table of verdicts: against the reference's values."""
    from autograder.judging.judge import Judgements
    from autograder.judging.reference_truth import ReferenceTruth

    return Judgements(assignment, ReferenceTruth(assignment, catalogue), **options)


def judge_value(value, question, part, assignment, catalogue):
    """The full grader's verdict on one value as ``part``'s answer."""
    from autograder.judging.judge import Judge
    from autograder.judging.reference_truth import ReferenceTruth

    return Judge(assignment, ReferenceTruth(assignment, catalogue)).judge(value, question, part)


def sealed_table(assignment, key):
    """The student kit's table of verdicts: against a sealed key."""
    from autograder.judging.judge import Judgements
    from autograder.judging.sealed_truth import SealedTruth

    return Judgements(assignment, SealedTruth(key))


# ----------------------------------------------------------------------------- the student kit

def site_packages(python: Path) -> Path:
    return Path(subprocess.run([str(python), "-c", "import sysconfig; "
                                "print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())


def _link_tree(source: Path, target: Path) -> None:
    """Hard links where the file system allows (fast), copies elsewhere.  Not symbolic links:
    the sandbox hides the grader's own folders from student code, and a link into them."""
    def link(src: str, dst: str) -> None:
        try:
            os.link(src, dst)
        except OSError:
            shutil.copy2(src, dst)

    if source.is_dir():
        shutil.copytree(source, target, copy_function=link, symlinks=True)
    else:
        link(str(source), str(target))


OWN = ("autograder", "reference", "assignment", "templates", "graspgrade", "__editable__",
       "_graspgrade", "pip", "setuptools", "_distutils_hack", "pkg_resources")


def install_kit(wheel: Path, venv: Path) -> Path:
    """A fresh venv at ``venv`` with the student kit installed from its ``wheel`` and nothing
    of graspgrade's own: its dependencies are linked from this venv (no network), the kit
    itself pip-installed.  Returns the venv's bin folder.  The venv gets no pip of its own
    (ensurepip costs some 3 s of CPU per venv): this venv's pip installs into it, with
    ``--python``, as it would install into a student's."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=300)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q",
                    "--no-deps", "--no-index", str(wheel)], check=True, timeout=300)
    here, there = Path(sysconfig.get_paths()["purelib"]), site_packages(python)
    for entry in here.iterdir():
        if not entry.name.startswith(OWN) and entry.suffix != ".pth" and \
                not (there / entry.name).exists():
            _link_tree(entry, there / entry.name)
    return bindir


def kit_run(bindir: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(bindir / "graspgrade"), *args], capture_output=True, text=True,
                          timeout=300, env=env, cwd=bindir.parent)


# ----------------------------------------------------------------------------- a TA's batch

LATE_POLICY = "\n[late]\ndue = 2026-10-02T23:59:00-07:00\nper_day = 0.10\nmax = 0.30\n"
"""A late policy for week 3's toml: 10% a day, at most 30% (the tests that add it write the
same toml, so that its reference answers are computed once)."""


def graspgrade(*args, input=None, code=0, color=False):
    """Run the command line with ``args`` (made strings); assert its exit code."""
    from click.testing import CliRunner

    from autograder.cli.main import main

    result = CliRunner().invoke(main, [str(a) for a in args], input=input, color=color)
    assert result.exit_code == code, result.output
    return result


def gradebook_rows(out):
    """OUT/gradebook.csv as {submission: row}."""
    import csv
    import io

    text = (out / "gradebook.csv").read_text(encoding="utf-8")
    return {r["submission"]: r for r in csv.DictReader(io.StringIO(text))}


def copy_of_batch(folder, out, into):
    """A private copy of a graded class (its folder and OUT) under ``into``, the batch's
    memory of its folder pointing at the copy: for tests that change either."""
    import json

    shutil.copytree(folder, into / "downloads")
    shutil.copytree(out, into / "out")
    origin = into / "out" / "state" / "batch.json"
    state = json.loads(origin.read_text(encoding="utf-8"))
    state["folder"] = str(into / "downloads")
    origin.write_text(json.dumps(state), encoding="utf-8")
    return into / "downloads", into / "out"


HAND_INS = sorted(
    [(entry, "week3") for group in ("admin", "broken", "correct", "course", "mistakes",
                                    "notebooks") for entry in (FIXTURES / group).iterdir()]
    + [(entry, "week3") for entry in SAMPLES.iterdir()]
    + [(entry, week) for week in ("week4", "week5")
       for entry in (SAMPLES.parent.parent / week / "samples").iterdir()])
"""Every fixture submission (fixtures/nonsymmetric is an assignment, not a submission) and
every bundled sample, with the assignment it answers."""
EVERY_HAND_IN = os.environ.get("GRASPGRADE_TEST_EVERY_HAND_IN") == "1"
"""The tests that run HAND_INS again another way (the portable path, the installed kit) take a
sample of them, every way a run fails and every notebook among it; with
GRASPGRADE_TEST_EVERY_HAND_IN=1 they take every one (some minutes more on two cores)."""

_GRADERS: dict = {}


def every_part_checked(assignment):
    """``assignment`` with every part the key can hold set to ``kit = "check"`` (a number
    within a tolerance is hidden by default), so that the kit judges all it can."""
    import dataclasses

    questions = tuple(dataclasses.replace(q, parts=tuple(
        dataclasses.replace(p, kit="check") if p.answer_kind.sealable else p
        for p in q.parts)) for q in assignment.questions)
    return dataclasses.replace(assignment, questions=questions)


def sealed_graders() -> dict:
    """Per assignment: the assignment, the full grader's answers and a sealed key of them,
    once per process.  The key holds every part it can (:func:`every_part_checked`), so
    the kit's verdicts can be held to the full grader's.  Week 3's fixtures loop forever in
    scripts and cells, which end in 4 s, not 60; weeks 4 and 5 have no such hand-in and keep
    their limits (their course scripts take seconds of CPU, which a busy machine stretches
    past 4)."""
    if not _GRADERS:
        import dataclasses

        from autograder.authoring.assignment import load_assignment
        from autograder.authoring.catalogue import load_catalogue
        from autograder.authoring.keybuilder import build_key
        from autograder.judging.key import SealedKey

        for name in ("week3", "week4", "week5"):
            assignment = load_assignment(SAMPLES.parent.parent / name / "assignment.toml")
            if name == "week3":
                assignment = dataclasses.replace(assignment, limits=dataclasses.replace(
                    assignment.limits, time_s=4, notebook_s=60))
            assignment = every_part_checked(assignment)
            expected = load_catalogue(assignment)
            _GRADERS[name] = (assignment, expected,
                              SealedKey(build_key(assignment, expected), assignment))
    return _GRADERS


def run_once(path: Path, assignment, servers: tuple = (None, None)):
    """What the sandbox captures of a submission, to be judged as often as a test likes;
    ``servers``: the addresses of fork servers to fork its runs from (else they start
    afresh)."""
    from concurrent.futures import ThreadPoolExecutor

    from autograder.sandbox import capture, collect, start_runs

    from autograder.grading.pipeline import course_files

    submission = collect(path, course_files(assignment))
    try:
        with ThreadPoolExecutor(2) as pool:
            futures = start_runs(submission, assignment.limits, pool, 2,
                                 assignment.headings, *servers)
            return capture(submission, futures)
    finally:
        submission.close()


_SERVERS: dict = {}


def fork_servers(assignment) -> tuple:
    """The addresses of this test process's fork servers (scripts', kernels') for
    ``assignment``'s packages, started on first use and ended with the process: the corpus
    forks its runs from them, as a batch does (runs started afresh have tests of their own:
    tests/sandbox/, the adversarial suite).  Only the process that started a server may ask
    (one forked from it would take the server for dead: it is not its child)."""
    from autograder.sandbox import ForkServers

    packages = assignment.limits.packages
    if packages not in _SERVERS:
        _SERVERS[packages] = ForkServers(packages, notebooks=True)
        atexit.register(_SERVERS[packages].close)
    return _SERVERS[packages].addresses()


def _graded_both_ways(item: tuple[Path, str, tuple]) -> tuple:
    """One hand-in run once (forked from the fork servers at the addresses given), its
    capture judged by the full grader (revealed) and by the student kit's sealed key."""
    from autograder.grading.pipeline import judged

    path, name, servers = item
    assignment, expected, key = sealed_graders()[name]
    captured = run_once(path, assignment, servers)
    return (judged(captured, assignment, reference_table(assignment, expected), reveal=True),
            judged(captured, assignment, sealed_table(assignment, key)))


def summary(report) -> dict[str, tuple]:
    """What the student is told about each question, but the wording: verdicts, points,
    mistakes, details, readings, differing entries (the student's side) and the steps."""
    found = {}
    for q in report.questions:
        parts = []
        for p in q.parts:
            v, t = p.verdict, p.trace
            steps = None if t is None else (
                t.first_wrong and (t.first_wrong.step.id, t.first_wrong.value.name,
                                   t.first_wrong.check.entries,
                                   tuple(map(str, t.first_wrong.check.got))),
                t.chain_break, tuple(f.step.id for f in t.harmless), t.cut)
            parts.append((v.status, v.credit, v.mistakes, v.details, v.notes, v.reading,
                          tuple((d.row, d.col, str(d.got), d.place) for d in v.diff),
                          v.shape_problem, steps))
        found[q.question.id] = (q.verdict, q.score, q.mistakes, tuple(parts))
    return found


def graded_both_ways(hand_ins: list[tuple[Path, str]]) -> list[tuple]:
    """Each (hand-in, assignment name) run once and judged both ways (full report revealed,
    kit report), in as many worker processes as there are cores, its runs forked from this
    process's fork servers."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from autograder.grading.pipeline import default_jobs

    graders = sealed_graders()
    jobs = [(path, name, fork_servers(graders[name][0])) for path, name in hand_ins]
    context = multiprocessing.get_context(
        "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    with ProcessPoolExecutor(default_jobs(), mp_context=context) as pool:
        return list(pool.map(_graded_both_ways, jobs))


@pytest.fixture(scope="session")
def corpus(tmp_path_factory) -> dict[str, tuple]:
    """Every hand-in of HAND_INS graded once, by the full grader and by the kit, in as many
    worker processes as there are cores: ``"week3/name"`` -> (path, assignment, full report
    (revealed), kit report).  The tests of the student view and of the kit share it; under
    pytest-xdist the first worker to ask grades it and the others read its pickle (the
    session's base folder is theirs alike)."""
    if os.environ.get("PYTEST_XDIST_WORKER") and hasattr(os, "fork"):
        import fcntl
        import pickle

        shared = tmp_path_factory.getbasetemp().parent
        with open(shared / "corpus.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            stored = shared / "corpus.pickle"
            if not stored.exists():
                stored.write_bytes(pickle.dumps(graded_both_ways(HAND_INS)))
            reports = pickle.loads(stored.read_bytes())
    else:
        reports = graded_both_ways(HAND_INS)
    graders = sealed_graders()
    return {f"{name}/{path.name}": (path, graders[name][0], full, kit)
            for (path, name), (full, kit) in zip(HAND_INS, reports)}


@pytest.fixture(scope="session")
def revealed(corpus):
    """``revealed("one_finger.py")``: a hand-in's full report (revealed) from the corpus, by
    its file or folder name (and ``week=``, week 3 unless given)."""
    return lambda name, week="week3": corpus[f"{week}/{name}"][2]
