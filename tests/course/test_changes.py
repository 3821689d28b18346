"""`graspgrade compare` and `batch --dry-run`: what a grader or assignment change did to a
class, question by question, with the new feedback as the reason and the TA's decisions."""

import csv
import io
import json
from dataclasses import asdict
from pathlib import Path

import pytest

from autograder.course.changes import ChangesError, compare, render_comparison
from autograder.course.gradebook import Row, grades_json
from conftest import graspgrade

# ----------------------------------------------------------------------------- made by hand


def question(verdict, score, *mistakes, override=None):
    return {"score": score, "verdict": verdict, "mistakes": list(mistakes),
            **({"override": override} if override else {})}


def decision(verdict, score, graded, *, stale=False, by="tara", comment="accepted"):
    return {"verdict": verdict, "score": score, "comment": comment, "by": by,
            "at": "2026-12-13T14:02:00+00:00", "stale": stale,
            "graded": None if stale else {"verdict": graded[0], "score": graded[1]}}


def write_batch(out, folder, assignment, rows, feedback=None):
    """A batch's folder as `batch` leaves it, as far as `compare` reads it: grades.json,
    each submission's report JSON (feedback, decisions) and saved row (its files' hash),
    and the folder it was graded from."""
    feedback = feedback or {}
    (out / "reports").mkdir(parents=True)
    (out / "state" / "rows").mkdir(parents=True)
    (out / "grades.json").write_text(grades_json(rows, assignment), encoding="utf-8")
    (out / "state" / "batch.json").write_text(
        json.dumps({"folder": str(folder), "assignment": None}), encoding="utf-8")
    for row in rows:
        (out / "state" / "rows" / f"{row.submission}.json").write_text(
            json.dumps(asdict(row)), encoding="utf-8")
        report = {"submission": row.submission, "questions": [
            {"id": qid, "verdict": q["verdict"], "score": q["score"],
             "feedback": feedback.get((row.submission, qid), f"{qid} as graded."),
             "override": q.get("override")} for qid, q in row.questions.items()]}
        (out / "reports" / f"{row.submission}.json").write_text(json.dumps(report),
                                                                encoding="utf-8")
    return out


def row(submission, questions, *, student=None, files="same", penalty=0.0):
    total = sum(q["score"] for q in questions.values())
    return Row(submission, student or submission, total, 100.0, "graded", questions,
               files=files, penalty=penalty)


@pytest.fixture
def two_batches(tmp_path, assignment):
    """Before and after a grader change: ann's Q3 went from incorrect (sign-flipped) to
    correct; ben's Q1 is decided by a TA on the same files, and the grader beneath it went
    from needs-review to incorrect; cat's files changed and her Q2 lost points; dan left;
    eve arrived."""
    folder = tmp_path / "downloads"
    kept = decision("correct", 20, ("needs-review", 0))
    old = write_batch(tmp_path / "old", folder, assignment, [
        row("ann", {"Q1": question("correct", 20), "Q3": question("incorrect", 0,
                                                                  "sign-flipped")}),
        row("ben", {"Q1": question("correct", 20, override=kept)}),
        row("cat", {"Q2": question("correct", 20)}, files="first"),
        row("dan", {"Q1": question("correct", 20)}),
    ])
    new = write_batch(tmp_path / "new", folder, assignment, [
        row("ann", {"Q1": question("correct", 20), "Q3": question("correct", 25)}),
        row("ben", {"Q1": question("correct", 20, "one-finger", override=decision(
            "correct", 20, ("incorrect", 0)))}),
        row("cat", {"Q2": question("partial", 10, "scaled")}, files="second"),
        row("eve", {"Q1": question("incorrect", 0)}),
    ], feedback={("ann", "Q3"): "Correct. Accepted with: the new tolerance.",
                 ("cat", "Q2"): "Not the expected answer.\n[scaled] A multiple of it."})
    return old, new


def test_a_changed_question_is_listed_with_the_new_feedback_and_the_totals_that_moved(
        two_batches):
    found = compare(*two_batches)
    changed = {s.submission: s for s in found.of_kind("changed")}
    assert sorted(changed) == ["ann", "cat"]  # ben's decision holds his grade
    q3 = changed["ann"].questions[0]
    assert (q3.question, q3.old.verdict, q3.old.mistakes, q3.new.verdict, q3.new.score) == \
        ("Q3", "incorrect", ("sign-flipped",), "correct", 25)
    assert q3.reason == "Correct. Accepted with: the new tolerance."
    assert (changed["ann"].old.total, changed["ann"].new.total) == (20, 45)
    assert changed["cat"].files_changed and not changed["ann"].files_changed
    assert (found.up, found.down, found.common, found.unchanged) == (1, 1, 3, 1)
    assert [s.question for s in found.shifts] == ["Q1", "Q2", "Q3"]

    text = render_comparison(found, "text")
    assert "2 of 3 submissions changed, 1 unchanged; 1 added, 1 removed." in text
    assert " ann: total 20 → 45\n   Q3   incorrect 0 → correct 25; mistakes sign-flipped → " \
        "none\n        Correct. Accepted with: the new tolerance.\n" in text
    assert " cat: total 20 → 10 · its files changed too" in text
    assert "the files of 1 submission changed between the two batches (cat)" in text
    assert "Only in the new batch\n eve: total 0" in text
    assert "Only in the old batch\n dan: total 20" in text
    assert " Q3   correct 0 → 1, incorrect 1 → 0" in text

    md = render_comparison(found, "md")
    assert "| Q3 | incorrect 0 | correct 25 | sign-flipped | none |" in md
    assert "- \\[scaled\\] A multiple of it." in md  # each feedback line, escaped
    html = render_comparison(found, "html")
    assert '<td class="reason">Not the expected answer.\n[scaled] A multiple of it.</td>' in html
    lines = list(csv.DictReader(io.StringIO(render_comparison(found, "csv"))))
    ann = next(r for r in lines if r["submission"] == "ann")
    assert (ann["change"], ann["question"], ann["old verdict"], ann["new verdict"],
            ann["old score"], ann["new score"], ann["old mistakes"], ann["new total"]) == \
        ("changed", "Q3", "incorrect", "correct", "0", "25", "sign-flipped", "45")
    assert {(r["change"], r["submission"]) for r in lines} >= {("added", "eve"),
                                                               ("removed", "dan")}


def test_a_decision_on_unchanged_files_stays_applied_and_the_comparison_says_so(two_batches):
    found = compare(*two_batches)
    (ben,) = found.decisions
    assert (ben.submission, ben.question, ben.state) == ("ben", "Q1", "kept")
    assert ben.sentence == (
        "decided correct (20) by tara 2026-12-13 (accepted): stays applied, its files did "
        "not change; the grader beneath it now says incorrect (0), where it said "
        "needs-review (0)")
    for fmt in ("text", "md", "html", "csv"):
        assert "stays applied, its files did not change" in render_comparison(found, fmt)


def test_a_decision_gone_stale_removed_or_new_is_said_and_its_grade_listed(tmp_path,
                                                                            assignment):
    folder = tmp_path / "downloads"
    applied = decision("correct", 25, ("incorrect", 0))
    old = write_batch(tmp_path / "old", folder, assignment, [
        row("ann", {"Q3": question("correct", 25, override=applied)}),
        row("ben", {"Q3": question("correct", 25, override=applied)}),
        row("cat", {"Q3": question("incorrect", 0)})])
    new = write_batch(tmp_path / "new", folder, assignment, [
        row("ann", {"Q3": question("incorrect", 0, override=decision(
            "correct", 25, None, stale=True))}, files="edited"),
        row("ben", {"Q3": question("incorrect", 0)}),
        row("cat", {"Q3": question("correct", 25, override=applied)})])
    found = compare(old, new)
    said = {d.submission: d for d in found.decisions}
    assert {s: d.state for s, d in said.items()} == {"ann": "stale", "ben": "gone",
                                                     "cat": "new"}
    assert said["ann"].sentence.endswith("no longer applied, the files changed since it was "
                                         "made; review it again")
    assert "no longer in overrides.toml" in said["ben"].sentence
    assert said["cat"].sentence.endswith("applied now, in place of the grader's incorrect (0)")
    assert [s.submission for s in found.of_kind("changed")] == ["ann", "ben", "cat"]


def test_batches_of_different_downloads_are_refused_in_one_line(tmp_path, assignment):
    old = write_batch(tmp_path / "old", tmp_path / "week3", assignment,
                      [row(n, {"Q1": question("correct", 20)}) for n in ("ann", "ben", "cat")])
    new = write_batch(tmp_path / "new", tmp_path / "week4", assignment,
                      [row(n, {"Q1": question("correct", 20)}) for n in ("cat", "dan", "eve")])
    with pytest.raises(ChangesError, match="not batches of the same download: they were "
                       r"graded from .*week3 and .*week4, and share 1 of their 3 and 3"):
        compare(old, new)
    result = graspgrade("compare", old, new, code=1)
    assert result.output.count("\n") == 1 and "Traceback" not in result.output
    assert "has no grades.json" in graspgrade("compare", old, tmp_path, code=1).output


def test_one_download_graded_from_two_folders_is_compared_with_a_note(tmp_path, assignment):
    rows = [row(n, {"Q1": question("correct", 20)}) for n in ("ann", "ben", "cat")]
    old = write_batch(tmp_path / "old", tmp_path / "here", assignment, rows)
    new = write_batch(tmp_path / "new", tmp_path / "there", assignment, rows[1:])
    found = compare(old, new)
    assert [s.submission for s in found.of_kind("removed")] == ["ann"]
    assert "their submissions are compared by id" in found.notes[0]


HOSTILE = "=HYPERLINK(\"http://x\",\"y\")<script>alert(1)</script>**b** [l](http://x)\x1b[2J\nZ"


def test_hostile_names_and_feedback_are_inert_in_every_format(tmp_path, assignment):
    sid = "=SUM(A1)<b>*x*"
    folder = tmp_path / "downloads"
    old = write_batch(tmp_path / "old", folder, assignment, [
        row(sid, {"Q1": question("incorrect", 0)}, student=HOSTILE)])
    new = write_batch(tmp_path / "new", folder, assignment, [
        row(sid, {"Q1": question("correct", 20)}, student=HOSTILE)],
        feedback={(sid, "Q1"): "=1+1 yours: <img src=x onerror=alert(1)> | `x` \u202e"})
    found = compare(old, new)
    text = render_comparison(found, "text")
    assert "\x1b" not in text and "\u202e" not in text and "\\x1b[2J\\nZ" in text
    html = render_comparison(found, "html")
    assert "<script>" not in html and "<img" not in html and "<b>*x*" not in html
    assert "&lt;script&gt;" in html and "&lt;img src=x" in html
    md = render_comparison(found, "md")
    assert "<script>" not in md and "<img" not in md and "&lt;script&gt;" in md
    assert "\\*\\*b\\*\\* \\[l\\](http://x)" in md and "\\| \\`x\\`" in md
    assert "\\x1b" in md and "\x1b" not in md
    cells = [c for line in csv.reader(io.StringIO(render_comparison(found, "csv")))
             for c in line]
    assert "'=SUM(A1)<b>*x*" in cells and "'=1+1 yours: <img src=x onerror=alert(1)> | " \
        "`x` \\u202e" in cells
    assert not [c for c in cells if c.startswith(("=", "+", "@"))]


def test_compare_writes_every_format_with_out_and_prints_the_one_asked(two_batches,
                                                                       tmp_path):
    old, new = two_batches
    result = graspgrade("compare", old, new, "--out", tmp_path / "changes")
    assert "2 submissions changed, 1 added, 1 removed -> " in result.output
    assert sorted(p.name for p in (tmp_path / "changes").iterdir()) == [
        "changes.csv", "changes.html", "changes.md", "changes.txt"]
    assert (tmp_path / "changes" / "changes.md").read_text(encoding="utf-8") == \
        graspgrade("compare", old, new, "--format", "md").stdout
    assert graspgrade("compare", old, new).stdout.startswith("What changed · Week 3")
    graspgrade("compare", old, new, "--out", tmp_path / "x", "--format", "md", code=2)


# ----------------------------------------------------------------------------- graded


SPRING = {"answers.py": "import sympy as sp\n\n\ndef stiffness():\n    return sp.Integer(250)"
                         "\n\n\ndef deflection():\n    return sp.Rational(1, 25)\n",
          "assignment.toml": """\
[assignment]
id = "spring"
title = "A spring"

[[question]]
id = "stiffness"
title = "The spring's stiffness, in N/m"
points = 10
kind = "number"
tolerance = 0.001
reference = "answers.py:stiffness"
names = ["k"]

[[question]]
id = "deflection"
title = "Its deflection under 10 N, in m"
points = 10
kind = "number"
tolerance = 0.001
reference = "answers.py:deflection"
names = ["x"]
"""}


def spring(folder: Path, tolerance: str = "0.001") -> Path:
    """A two-number assignment (its answers cost nothing to compute), both numbers judged
    within ``tolerance``."""
    folder.mkdir()
    for name, text in SPRING.items():
        (folder / name).write_text(text.replace("0.001", tolerance), encoding="utf-8")
    return folder / "assignment.toml"


@pytest.fixture(scope="module")
def decided_class(tmp_path_factory):
    """One hand-in graded once, both its numbers 0.5% off (wrong within 0.1%), with a TA's
    decision that its deflection is right, written by hand before the batch."""
    root = tmp_path_factory.mktemp("changes")
    folder = root / "downloads"
    folder.mkdir()
    (folder / "zoe.py").write_text("k = 251.25\nx = 0.0402\n", encoding="utf-8")
    out = root / "out"
    out.mkdir()
    (out / "overrides.toml").write_text(
        '[[override]]\nsubmission = "zoe"\nquestion = "deflection"\nverdict = "correct"\n'
        'by = "tara"\ncomment = "rounded as the handout says"\n', encoding="utf-8")
    assignment = spring(root / "spring")
    graspgrade("batch", folder, "--out", out, "--jobs", "1", "--assignment", assignment)
    return folder, out, assignment


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*")
            if p.is_file()}


def test_a_dry_run_shows_a_tolerance_edit_and_leaves_out_as_it_was(decided_class, tmp_path):
    folder, out, _ = decided_class
    edited = spring(tmp_path / "spring", tolerance="0.01")
    before = snapshot(out)
    result = graspgrade("batch", folder, "--out", out, "--dry-run", "--assignment", edited)
    assert snapshot(out) == before
    assert "dry run: 1 graded again, 0 reused; nothing in" in result.stderr
    shown = result.stdout
    assert "From " + str(out) + "\nto   this dry run\n" in shown
    assert " zoe: total 10 → 20\n   stiffness incorrect 0 → correct 10\n" \
        "        Correct. Accepted with: within the tolerance of 0.01.\n" in shown
    assert " zoe deflection: decided correct (10) by tara (rounded as the handout says): " \
        "stays applied, its files did not change; the grader beneath it now says correct " \
        "(10), where it said incorrect (0)" in shown
    assert "deflection" not in shown.split("Changed")[1].split("Verdicts")[0]  # its grade held


def test_a_dry_run_of_an_unchanged_grader_reuses_every_row_and_says_so(decided_class):
    folder, out, assignment = decided_class
    before = snapshot(out)
    result = graspgrade("batch", folder, "--out", out, "--dry-run", "--assignment", assignment)
    assert snapshot(out) == before
    assert "0 graded again, 1 reused; nothing was graded again" in result.stderr
    assert "--force grades every submission again" in result.stderr
    assert "Nothing changed: every verdict, score, mistake and total of the 1 submission " \
        "is the same, and every decision stays applied." in result.stdout


def test_a_dry_run_needs_an_earlier_batch_in_out(decided_class, tmp_path):
    folder, _, assignment = decided_class
    result = graspgrade("batch", folder, "--out", tmp_path / "new", "--dry-run",
                        "--assignment", assignment, code=1)
    assert "holds no batch to compare with" in result.output
    assert not (tmp_path / "new").exists()
