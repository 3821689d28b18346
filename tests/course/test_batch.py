"""`graspgrade batch`: a mixed class folder, in parallel, resumable, into a gradebook."""

import csv
import io
import json
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest
from click.testing import CliRunner

from autograder.authoring.assignment import load_assignment
from autograder.cli.main import main
from autograder.course.batch import Batch
from autograder.course.downloads import discover, renames
from autograder.course.gradebook import summarise
from autograder.grading.pipeline import grade
from conftest import ADVERSARIAL, FIXTURES, SAMPLES


@pytest.fixture(scope="module")
def classroom(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    shutil.copytree(SAMPLES / "alice", folder / "alice")
    shutil.copy(SAMPLES / "dave_paper_notation.py", folder / "dave.py")
    shutil.copy(FIXTURES / "notebooks" / "q2_raises.ipynb", folder / "nina.ipynb")
    with zipfile.ZipFile(folder / "zoe.zip", "w") as zf:
        zf.write(FIXTURES / "mistakes" / "one_finger.py", "week3/Kb_left-finger.py")
    shutil.copy(FIXTURES / "mistakes" / "structural.py", folder / "smithjo_1234_5678_Kb.py")
    shutil.copy(FIXTURES / "correct" / "q2_three_springs.py",
                folder / "smithjo_late_1234_5679_Kb_soft.py")
    shutil.copy(ADVERSARIAL / "binary_junk.py", folder / "junk.py")
    shutil.copy(ADVERSARIAL / "infinite_loop.py", folder / "hang.py")
    (folder / "submission_77").mkdir()
    shutil.copy(FIXTURES / "mistakes" / "paper_typo.py", folder / "submission_77" / "Kb.py")
    (folder / "submission_metadata.yml").write_text(
        "submission_77:\n  :submitters:\n  - :name: Jane Doe\n    :sid: '4242'\n",
        encoding="utf-8")
    return folder


def gradebook(out):
    return list(csv.DictReader(io.StringIO((out / "gradebook.csv").read_text(encoding="utf-8"))))


def run_batch(folder, out, assignment_path, **kw):
    batch = Batch(folder, out, load_assignment(assignment_path), jobs=2,
                  assignment_path=assignment_path, **kw)
    return batch.run()


@pytest.fixture(scope="module")
def clean_run(classroom, short_assignment, tmp_path_factory):
    out = tmp_path_factory.mktemp("clean")
    entries, progress, interrupted = run_batch(classroom, out, short_assignment)
    return out, entries, progress, interrupted


def test_discovery_groups_lms_exports(classroom):
    entries = {e.name: e for e in discover(classroom)}
    assert sorted(entries) == ["alice", "dave", "hang", "junk", "nina", "smithjo_1234",
                               "submission_77", "zoe"]
    assert len(entries["smithjo_1234"].paths) == 2
    assert entries["smithjo_1234"].student == "smithjo (1234)"
    assert entries["submission_77"].student == "Jane Doe (4242)"


def test_a_mixed_folder_gives_one_row_each(clean_run):
    out, entries, progress, interrupted = clean_run
    rows = {r["submission"]: r for r in gradebook(out)}
    assert not interrupted and progress.done == len(entries) == len(rows) == 8
    # every question right: Q1-Q4's 100 points and the bonus Q5's 10 above them
    assert rows["alice"]["total"] == "110" and rows["alice"]["status"] == "graded"
    assert rows["dave"]["total"] == "110"
    assert rows["junk"]["status"] == "error" and rows["hang"]["status"] == "error"
    assert rows["nina"]["Q2 verdict"] == "incorrect" and rows["nina"]["Q1 verdict"] == "correct"
    assert rows["zoe"]["Q1 verdict"] == "incorrect"
    assert rows["smithjo_1234"]["Q1 verdict"] == "partial"  # twist-order, from Kb.py
    assert rows["smithjo_1234"]["Q2 verdict"] == "correct"  # from Kb_soft.py
    assert set(rows["alice"]) >= {"submission", "student", "total", "max", "Q1 score",
                                  "Q1 verdict", "Q5 verdict", "status"}
    for name in rows:
        for suffix in ("html", "md", "json"):
            assert (out / "reports" / f"{name}.{suffix}").exists()


def test_the_summary_counts_the_mistakes(clean_run, short_assignment):
    out, entries, *_ = clean_run
    batch = Batch(out, out, load_assignment(short_assignment), jobs=1)
    summary = summarise(batch.rows(entries), load_assignment(short_assignment))
    counts = {(m["question"], m["code"]): m["submissions"] for m in summary["mistakes"]}
    assert counts[("Q1", "one-finger")] == ["zoe"]
    assert counts[("Q1", "paper-typo")] == ["submission_77"]
    assert counts[("Q2", "no-tip-compliance")] == ["nina"]
    html = (out / "summary.html").read_text(encoding="utf-8")
    assert "<svg" in html and "one-finger" in html and "Jane Doe (4242)" in html
    assert "hang" in (out / "summary.md").read_text(encoding="utf-8")


def test_a_rerun_with_nothing_new_grades_nothing(clean_run, classroom, short_assignment):
    out, *_ = clean_run
    before = (out / "gradebook.csv").read_text(encoding="utf-8")
    _, progress, _ = run_batch(classroom, out, short_assignment)
    assert progress.skipped == progress.total == 8
    assert (out / "gradebook.csv").read_text(encoding="utf-8") == before


RERUN = """import sys
from autograder.cli.main import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print(sorted(m for m in ("sympy.core", "jinja2", "nbformat", "rich") if m in sys.modules))
"""


def test_a_rerun_with_nothing_new_imports_no_sympy_and_redraws_only_a_missing_summary(
        clean_run, classroom, short_assignment, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(clean_run[0], out)
    summary = {p: p.read_bytes() for p in (out / "summary.html", out / "summary.md")}
    (out / "summary.md").unlink()
    run_batch(classroom, out, short_assignment)  # nothing new, but a summary to draw again
    assert {p: p.read_bytes() for p in summary} == summary
    drawn = (out / "summary.html").stat().st_mtime_ns
    rerun = subprocess.run([sys.executable, "-c", RERUN, "batch", str(classroom), "--out",
                            str(out), "--assignment", str(short_assignment)],
                           cwd=Path(__file__).parents[2], capture_output=True, text=True,
                           timeout=120)
    assert "8 submissions, all unchanged since the last run" in rerun.stderr, rerun.stderr
    assert rerun.stdout.splitlines()[-1] == "[]"  # none of sympy, jinja2, nbformat, rich
    assert (out / "summary.html").stat().st_mtime_ns == drawn  # not written again


def test_an_interrupted_batch_resumes_to_the_clean_gradebook(clean_run, classroom,
                                                             short_assignment, tmp_path):
    seen = []

    def interrupt_after_two(progress, row):
        if row is not None:
            seen.append(row.submission)
            if len(seen) == 2:
                raise KeyboardInterrupt

    batch = Batch(classroom, tmp_path, load_assignment(short_assignment), jobs=2,
                  assignment_path=short_assignment)
    _, _, interrupted = batch.run(interrupt_after_two)
    assert interrupted and len(gradebook(tmp_path)) == 2  # consistent: the finished rows
    _, progress, interrupted = run_batch(classroom, tmp_path, short_assignment)
    assert not interrupted and progress.skipped == 2
    clean = clean_run[0]
    assert gradebook(tmp_path) == gradebook(clean)


@pytest.mark.parametrize("every, written", [(3600.0, 1), (0.0, 3)])
def test_the_gradebook_is_written_at_most_once_an_interval_and_at_the_end(
        every, written, classroom, short_assignment, tmp_path, monkeypatch):
    """Each row is kept the moment it arrives; the gradebook and summary, which hold every
    row, are written again at most every PUBLISH_EVERY_S, and once at the end (after each
    row, 10,000 submissions would rewrite them 10,000 times)."""
    import autograder.course.batch as batch_module

    folder = tmp_path / "class"
    folder.mkdir()
    for name in ("dave.py", "junk.py"):
        shutil.copy(classroom / name, folder / name)
    publish, published = Batch.publish, []
    monkeypatch.setattr(batch_module, "PUBLISH_EVERY_S", every)
    monkeypatch.setattr(Batch, "publish", lambda self, names, renamed: published.append(
        len(list((tmp_path / "out" / "state" / "rows").iterdir())))
        or publish(self, names, renamed))
    run_batch(folder, tmp_path / "out", short_assignment)
    assert len(published) == written and published[-1] == 2
    assert {r["submission"] for r in gradebook(tmp_path / "out")} == {"dave", "junk"}


def test_a_changed_submission_is_regraded_and_force_regrades_all(classroom, short_assignment,
                                                                 tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(classroom / "dave.py", folder / "dave.py")
    shutil.copy(FIXTURES / "mistakes" / "one_finger.py", folder / "bob.py")
    run_batch(folder, tmp_path / "out", short_assignment)
    shutil.copy(FIXTURES / "correct" / "link_general_positive.py", folder / "bob.py")
    _, progress, _ = run_batch(folder, tmp_path / "out", short_assignment)
    assert progress.skipped == 1
    assert {r["submission"]: r["total"] for r in gradebook(tmp_path / "out")}["bob"] == "110"
    _, progress, _ = run_batch(folder, tmp_path / "out", short_assignment, force=True)
    assert progress.skipped == 0


def test_a_submission_that_kills_its_parent_costs_only_its_own_row(short_assignment,
                                                                   tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(ADVERSARIAL / "kills_grader.py", folder / "mallory.py")
    for name in ("quinn", "rita", "sam"):
        shutil.copy(FIXTURES / "correct" / "q2_three_springs.py", folder / f"{name}.py")
    run_batch(folder, tmp_path / "out", short_assignment)
    rows = {r["submission"]: r for r in gradebook(tmp_path / "out")}
    # confined, it cannot reach its worker at all; unconfined, the killed worker is its row
    assert float(rows["mallory"]["total"]) == 0
    assert all(rows[n]["Q2 verdict"] == "correct" for n in ("quinn", "rita", "sam")), rows


def test_a_worker_killed_with_sigkill_is_an_error_row_and_a_rerun_completes_it(
        short_assignment, tmp_path, monkeypatch, request):
    import multiprocessing
    import os
    import signal
    import threading

    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(FIXTURES / "correct" / "q2_three_springs.py", folder / "ann.py")
    slow = (FIXTURES / "correct" / "q2_three_springs.py").read_text(encoding="utf-8")
    (folder / "ben.py").write_text("import time\ntime.sleep(2)\n" + slow, encoding="utf-8")
    killed = []

    def kill_running_workers():
        for worker in multiprocessing.active_children():
            if worker.name == "graspgrade worker" and worker.is_alive():
                os.kill(worker.pid, signal.SIGKILL)
                killed.append(worker.pid)

    def after_ann(progress, row):  # one job at a time: ben's worker starts right after
        if row is not None and row.submission == "ann":
            threading.Timer(0.8, kill_running_workers).start()

    # other tests' runs make graspgrade-* folders in the shared temporary folder: a private
    # one, with a short path (the fork server's socket lives there)
    private = tempfile.mkdtemp(prefix="gg-")
    monkeypatch.setattr(tempfile, "tempdir", private)
    request.addfinalizer(lambda: shutil.rmtree(private, ignore_errors=True))
    batch = Batch(folder, tmp_path / "out", load_assignment(short_assignment), jobs=1,
                  assignment_path=short_assignment)
    scratch = set(Path(tempfile.gettempdir()).glob("graspgrade-*"))
    batch.run(after_ann)
    rows = {r["submission"]: r for r in gradebook(tmp_path / "out")}
    assert len(killed) == 1  # the one worker, grading ben
    # the killed worker's temporary folders went with the batch's
    assert set(Path(tempfile.gettempdir()).glob("graspgrade-*")) == scratch
    assert rows["ben"]["status"] == "error" and rows["ann"]["status"] == "graded"
    _, progress, _ = run_batch(folder, tmp_path / "out", short_assignment)
    assert progress.skipped == 1  # only the killed worker's submission is graded again
    assert {r["status"] for r in gradebook(tmp_path / "out")} == {"graded"}


def test_the_budget_counts_the_scripts_forked_from_the_batchs_server(
        short_assignment, tmp_path, monkeypatch):
    """Six endless loops, each stopped by its own limit of 1 s, use 6 s of CPU time in all,
    in processes forked from the batch's server rather than under the worker: the budget
    of 4 s still stops the submission, and its neighbour is graded."""
    import dataclasses

    from autograder.course import batch as batch_module

    folder = tmp_path / "class"
    (folder / "lena").mkdir(parents=True)
    for n in range(6):
        shutil.copy(ADVERSARIAL / "infinite_loop.py", folder / "lena" / f"loop{n}.py")
    shutil.copy(FIXTURES / "correct" / "q2_three_springs.py", folder / "bob.py")
    assignment = load_assignment(short_assignment)
    tight = dataclasses.replace(assignment, limits=dataclasses.replace(
        assignment.limits, time_s=1, notebook_s=1))  # a budget of 4 s of CPU time
    monkeypatch.setattr(batch_module, "WORKER_GRACE_S", 0.0)
    Batch(folder, tmp_path / "out", tight, jobs=2, assignment_path=short_assignment).run()
    rows = {row["submission"]: row for row in gradebook(tmp_path / "out")}
    assert rows["lena"]["status"] == "error" and rows["bob"]["status"] == "graded"
    summary = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert "lena" in summary and "more than its budget of computing time" in summary


def test_the_cli_prints_a_summary_line(classroom, short_assignment, tmp_path):
    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(classroom / "dave.py", one / "dave.py")
    result = CliRunner().invoke(main, ["batch", str(one), "--out", str(tmp_path / "out"),
                                       "--assignment", str(short_assignment)])
    assert result.exit_code == 0, result.output
    assert "1 submission: 1 graded now, 0 unchanged, 0 with errors" in result.stdout
    assert "[1/1] dave: 110/100 (graded)" in result.stderr  # the bonus Q5 above the 100


def test_the_summary_line_and_the_summary_count_the_same_submissions_with_errors(tmp_path):
    """A hand-in whose code failed but whose written answers wait for a person is under
    review, and was left out of the line's "with errors" that the summary counted it in."""
    kim = tmp_path / "class" / "kim"
    kim.mkdir(parents=True)
    (kim / "Left-Right-GraspMatrix.py").write_text("raise ValueError('no fint yet')\n",
                                                   encoding="utf-8")
    (kim / "writeup.md").write_text("## Q1.3\n\nThe min rule keeps every finger pushing.\n",
                                    encoding="utf-8")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["batch", str(kim.parent), "--out", str(out),
                                       "--assignment", "week4"])
    assert result.exit_code == 0, result.output
    assert gradebook(out)[0]["status"] == "needs-review"
    assert "1 submission: 1 graded now, 0 unchanged, 1 with errors" in result.stdout
    assert "· 1 with errors" in (out / "summary.md").read_text(encoding="utf-8")


def test_entries_that_share_a_name_each_keep_their_own_row(short_assignment, tmp_path):
    folder, out = tmp_path / "class", tmp_path / "out"
    shutil.copytree(SAMPLES / "alice", folder / "carl")
    shutil.copy(FIXTURES / "mistakes" / "one_finger.py", folder / "carl.py")
    result = CliRunner().invoke(main, ["batch", str(folder), "--out", str(out),
                                       "--assignment", str(short_assignment)])
    assert result.exit_code == 0, result.output
    rows = {r["submission"]: r for r in gradebook(out)}
    assert rows["carl"]["total"] == "110"
    alone = grade(folder / "carl.py", load_assignment(short_assignment))
    assert float(rows["carl.py"]["total"]) == alone.score
    assert rows["carl.py"]["Q1 verdict"] == "incorrect" != rows["carl"]["Q1 verdict"]
    assert (out / "reports" / "carl.json").exists() and (out / "reports" / "carl.py.json").exists()
    note = "2 entries are named 'carl': carl/ → 'carl', carl.py → 'carl.py'"
    assert f"note: {note}" in result.stderr
    assert note in (out / "summary.md").read_text(encoding="utf-8")
    _, progress, _ = run_batch(folder, out, short_assignment)
    assert progress.skipped == 2  # the same ids on the next run: nothing is graded again


def test_submission_ids_are_unique_and_the_same_on_every_run(tmp_path):
    for folder in ("carl", "smithjo_1234"):
        (tmp_path / folder).mkdir()
    for file in ("carl.py", "carl.ipynb", "carl.py.zip", "smithjo_1234_5678_Kb.py"):
        (tmp_path / file).write_text("x = 1\n", encoding="utf-8")
    entries = discover(tmp_path)
    assert [(e.name, [p.name for p in e.paths]) for e in entries] == [
        ("carl", ["carl"]), ("carl.ipynb", ["carl.ipynb"]), ("carl.py", ["carl.py"]),
        ("carl.py~2", ["carl.py.zip"]), ("smithjo_1234", ["smithjo_1234"]),
        ("smithjo_1234~2", ["smithjo_1234_5678_Kb.py"])]
    assert discover(tmp_path) == entries
    assert renames(entries) == [
        "3 entries are named 'carl': carl/ → 'carl', carl.ipynb → 'carl.ipynb', "
        "carl.py → 'carl.py'",
        "2 entries are named 'carl.py': carl.py → 'carl.py', carl.py.zip → 'carl.py~2'",
        "2 entries are named 'smithjo_1234': smithjo_1234/ → 'smithjo_1234', "
        "the Canvas files of smithjo (1234) → 'smithjo_1234~2'"]


def test_a_notebook_without_cell_ids_is_graded_and_nbformat_says_nothing(short_assignment,
                                                                       tmp_path):
    """A notebook of format 4.5 whose cells lack ids (written by an older tool): nbformat
    warns about it each time it validates one, and that warning would land in the middle of
    the batch's progress lines.  The command runs as a TA runs it, its own process."""
    folder, out = tmp_path / "class", tmp_path / "out"
    folder.mkdir()
    pasted = FIXTURES / "course" / "pasted_notebook" / "week3.ipynb"
    shutil.copy(pasted, folder / "with_ids.ipynb")
    notebook = json.loads(pasted.read_text(encoding="utf-8"))
    assert (notebook["nbformat"], notebook["nbformat_minor"]) == (4, 5)
    for cell in notebook["cells"]:
        del cell["id"]
    (folder / "without_ids.ipynb").write_text(json.dumps(notebook), encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "autograder.cli", "batch", str(folder),
                           "--out", str(out), "--assignment", str(short_assignment)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr and "missing an id" not in done.stderr, done.stderr
    assert "[2/2]" in done.stderr  # (the progress lines are there to be spoiled)
    rows = {r["submission"]: r for r in gradebook(out)}
    assert rows["without_ids"]["status"] == "graded"
    assert rows["without_ids"]["total"] == rows["with_ids"]["total"] == "100"


def test_a_submission_past_its_computing_budget_is_an_error_row_and_the_batch_goes_on(
        short_assignment, tmp_path, monkeypatch):
    """Each submission's worker has a budget of CPU time (its own, its children's and its
    runs' forked from the batch's servers, a notebook's kernel among them): past it, its
    row is an error that says so, and the rest of the class is still graded.  Here the
    budget is 0.04 s, which starting a kernel exceeds long before the clock's backstop."""
    import dataclasses

    from autograder.course import batch as batch_module

    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(FIXTURES / "notebooks" / "q2_raises.ipynb", folder / "nina.ipynb")
    shutil.copy(FIXTURES / "correct" / "q2_three_springs.py", folder / "bob.py")
    assignment = load_assignment(short_assignment)
    tiny = dataclasses.replace(assignment, limits=dataclasses.replace(
        assignment.limits, time_s=0.01, notebook_s=0.01))  # 0.04 s of CPU per submission
    monkeypatch.setattr(batch_module, "WORKER_GRACE_S", 0.0)
    _, _, interrupted = Batch(folder, tmp_path / "out", tiny, jobs=2,
                              assignment_path=short_assignment).run()
    rows = {row["submission"]: row for row in gradebook(tmp_path / "out")}
    assert not interrupted and set(rows) == {"nina", "bob"}
    assert rows["nina"]["status"] == "error"
    summary = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert "more than its budget of computing time" in summary
