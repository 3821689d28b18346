"""A TA's decisions as data (OUT/overrides.toml): read strictly, written safely, kept by
every batch, flagged when the files they were made on change; and `graspgrade review`."""

import json
import shutil

import nbformat
import pytest

from autograder.authoring.assignment import load_assignment
from autograder.course.overrides import (
    Override,
    OverrideError,
    append_override,
    decisions,
    owners,
    parse_overrides,
)
from conftest import (FIXTURES, LATE_POLICY, SAMPLES, copy_of_batch, gradebook_rows,
                      graspgrade)

COURSE = FIXTURES / "course"


def toml(**entry):
    lines = ["[[override]]"] + [f"{k} = {json.dumps(v)}" for k, v in entry.items()]
    return "\n".join(lines) + "\n"


def test_an_omitted_score_or_verdict_follows_from_the_other(assignment):
    correct, partial, nothing = parse_overrides(
        toml(submission="a", question="Q3", verdict="correct")
        + toml(submission="a", question="Q1", score=7.5)
        + toml(submission="a", question="Q2", score=0), assignment)
    assert (correct.verdict, correct.score) == ("correct", 25)
    assert (partial.verdict, partial.score) == ("partial", 7.5)
    assert (nothing.verdict, nothing.score) == ("incorrect", 0)


@pytest.mark.parametrize("entry, complaint", [
    ({"submission": "a", "question": "Q3", "partail": 0.5, "verdict": "correct"},
     "unknown key 'partail'"),
    ({"submission": "a", "question": "Q9", "verdict": "correct"}, "not one of Q1, Q2"),
    ({"submission": "a", "question": "Q3", "verdict": "right"}, "'right' is not one of"),
    ({"submission": "a", "question": "Q3", "score": 26}, "outside 0..25"),
    ({"submission": "a", "question": "Q3", "verdict": "partial"}, "needs its score"),
    ({"submission": "a", "question": "Q3"}, "give a verdict, a score, or both"),
    ({"question": "Q3", "verdict": "correct"}, "'submission' is missing"),
    ({"submission": "a", "question": "Q3", "score": "20"}, "must be a number"),
    ({"submission": "a", "question": "Q3", "verdict": "correct", "comment": 3},
     "comment must be a string"),
])
def test_a_wrong_entry_is_refused_with_where_and_why(assignment, entry, complaint):
    with pytest.raises(OverrideError, match=complaint) as info:
        parse_overrides(toml(submission="ok", question="Q1", verdict="correct") + toml(**entry),
                        assignment, "OUT/overrides.toml")
    assert "OUT/overrides.toml, override 2" in str(info.value)


def test_a_file_that_is_not_toml_or_holds_other_tables_is_refused(assignment):
    with pytest.raises(OverrideError, match="not valid TOML"):
        parse_overrides("[[override]\n", assignment)
    with pytest.raises(OverrideError, match="only \\[\\[override\\]\\] tables"):
        parse_overrides("[gradebook]\nx = 1\n", assignment)


def test_a_hostile_comment_survives_the_file_unchanged(tmp_path, assignment):
    comment = 'quote " backslash \\ newline\n tab\t bell\x07 del\x7f ünï ☃ 𝔁 """'
    made = Override("doe (1)", "Q3", "correct", 25.0, comment, "ta", "2026-12-13T12:00:00",
                    "abc")
    (tmp_path / "overrides.toml").write_text("# my own notes\n[[override]]\n"
                                             'submission = "x"\nquestion = "Q1"\n'
                                             'score = 1', encoding="utf-8")
    append_override(tmp_path, made, assignment)
    text = (tmp_path / "overrides.toml").read_text(encoding="utf-8")
    assert text.startswith("# my own notes\n")  # the TA's own text is kept
    assert parse_overrides(text, assignment)[-1] == made


def test_a_hand_written_decision_is_pinned_to_the_files_it_first_meets(assignment):
    [entry] = parse_overrides(toml(submission="a", question="Q3", verdict="correct"),
                              assignment)
    pins = {}
    assert not decisions([entry], "files-1", pins)["Q3"].stale
    assert not decisions([entry], "files-1", pins)["Q3"].stale
    assert decisions([entry], "files-2", pins)["Q3"].stale
    edited = parse_overrides(toml(submission="a", question="Q3", score=10), assignment)
    assert not decisions(edited, "files-2", pins)["Q3"].stale  # a new decision


def test_a_decision_follows_the_files_it_was_made_on_to_a_renamed_submission(assignment):
    made, typo = parse_overrides(
        toml(submission="carl", question="Q2", verdict="correct", files="F")
        + toml(submission="karl", question="Q2", verdict="correct"), assignment)
    # carl.py was "carl" until the folder carl/ came: the decision is about carl.py's files
    owned, lost = owners([made, typo], {"carl": (("carl",), "G"),
                                        "carl.py": (("carl.py", "carl"), "F")}, {})
    assert owned == {"carl": [], "carl.py": [made]} and lost == [typo]
    owned, _ = owners([made], {"carl": (("carl",), "G"), "carl.py": (("carl.py", "carl"), "H")},
                      {})
    assert owned["carl"] == [made]  # neither has its files: the one it names by id, stale


# ----------------------------------------------------------------------------- with a batch





@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """A small class, graded once: pat only prints the critical radius (needs review), and
    doejohn handed Kb_left-finger.py in twice on Canvas: one finger only, then (late) Q1
    right."""
    root = tmp_path_factory.mktemp("class")
    folder = root / "downloads"
    folder.mkdir()
    shutil.copytree(COURSE / "radius_printed", folder / "pat")
    shutil.copy(FIXTURES / "mistakes" / "one_finger.py",
                folder / "doejohn_23456_1001_Kb_left-finger.py")
    shutil.copy(COURSE / "q1_only" / "Kb_left-finger.py",
                folder / "doejohn_late_23456_1002_Kb_left-finger-1.py")
    shutil.copy(SAMPLES / "dave_paper_notation.py", folder / "dave.py")
    notebook = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_markdown_cell("## Q4r"),
        nbformat.v4.new_code_cell("print('my radius is ready: 4242')\nr_crit = 7")])
    nbformat.write(notebook, folder / "nora.ipynb")
    out = root / "out"
    graspgrade("batch", folder, "--out", out, "--jobs", "2")
    return folder, out




def test_the_newest_version_is_graded_and_the_late_flag_kept(graded):
    folder, out = graded
    doe = gradebook_rows(out)["doejohn_23456"]
    assert doe["Q1 verdict"] == "correct" and doe["total"] == "20"  # not the one-finger one
    assert doe["late"] == "yes"
    assert "2 versions of Kb_left-finger.py: graded the newest, Kb_left-finger-1.py" \
        in doe["notes"]
    report = json.loads((out / "reports" / "doejohn_23456.json").read_text(encoding="utf-8"))
    assert report["notices"] == doe["notes"].split("; ")
    assert report["notices"][1] == "Late (marked late by Canvas): no late policy, no points taken"
    assert gradebook_rows(out)["dave"]["late"] == ""


def test_a_decision_made_with_review_survives_batch_and_force(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    assert gradebook_rows(out)["pat"]["Q4r verdict"] == "needs-review"
    result = graspgrade("review", out, "--by", "tara", input="c\nprinted value accepted\n")
    assert "pat · Q4r" in result.output and "critical radius: r = w" in result.output
    assert "1 decision recorded" in result.output
    for rerun in ((), ("--force",)):
        graspgrade("batch", folder, "--out", out, *rerun)
        pat = gradebook_rows(out)["pat"]
        assert pat["Q4r verdict"] == "correct" and pat["Q4r score"] == "10"
        assert "Q4r: overridden by tara" in pat["notes"] and "graded needs-review (0)" \
            in pat["notes"]
        report = json.loads((out / "reports" / "pat.json").read_text(encoding="utf-8"))
        q4r = next(q for q in report["questions"] if q["id"] == "Q4r")
        assert q4r["verdict"] == "correct" and q4r["score"] == 10
        assert q4r["override"]["by"] == "tara" and not q4r["override"]["stale"]
        assert q4r["override"]["graded"] == {"verdict": "needs-review", "score": 0.0}
        assert "Decided by tara" in q4r["feedback"]
        summary = (out / "summary.md").read_text(encoding="utf-8")
        assert "printed value accepted" in summary.split("## Decided by course staff")[1]
        student = (out / "feedback" / "pat.md").read_text(encoding="utf-8")
        assert "Decided by course staff" in student and "printed value accepted" in student
        assert "tara" not in student and "grader's verdict" not in student  # staff's


def test_a_decision_on_files_that_changed_is_stale_and_not_applied(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    graspgrade("review", out, "--submission", "pat", "--question", "Q4r", "--verdict", "correct",
           "--no-regrade")
    graspgrade("batch", folder, "--out", out)
    assert gradebook_rows(out)["pat"]["Q4r verdict"] == "correct"
    with (folder / "pat" / "Kj_left-finger.py").open("a", encoding="utf-8") as script:
        script.write("\n# edited after the decision\n")
    graspgrade("batch", folder, "--out", out)
    pat = gradebook_rows(out)["pat"]
    assert pat["Q4r verdict"] == "needs-review"
    assert "was made on other files and is not applied" in pat["notes"]
    report = json.loads((out / "reports" / "pat.json").read_text(encoding="utf-8"))
    assert next(q for q in report["questions"] if q["id"] == "Q4r")["override"]["stale"]
    assert "not applied" in (out / "summary.md").read_text(encoding="utf-8")


def test_a_regrade_request_overrides_any_question_and_a_typo_is_reported(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    (out / "overrides.toml").write_text(
        toml(submission="dave", question="Q1", score=15, comment="half the sign convention")
        + toml(submission="daev", question="Q1", verdict="correct"), encoding="utf-8")
    graspgrade("batch", folder, "--out", out)
    dave = gradebook_rows(out)["dave"]
    assert dave["Q1 score"] == "15" and dave["Q1 verdict"] == "partial"
    assert float(dave["total"]) == 105  # 5 of Q1's 20 taken; the bonus Q5's 10 kept
    summary = (out / "summary.md").read_text(encoding="utf-8")
    assert "name no submission of this batch, not applied: daev, Q1" in summary


def test_a_broken_overrides_file_stops_the_batch_with_one_line(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    before = (out / "gradebook.csv").read_text(encoding="utf-8")
    (out / "overrides.toml").write_text(toml(submission="dave", question="Q1", score=99),
                                        encoding="utf-8")
    result = graspgrade("batch", folder, "--out", out, code=1)
    assert "override 1 (dave, Q1): score 99 is outside 0..20" in result.output
    assert "Traceback" not in result.output and "internal error" not in result.output
    assert (out / "gradebook.csv").read_text(encoding="utf-8") == before


def test_review_stops_on_quit_and_keeps_what_was_decided(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    result = graspgrade("review", out, "--submission", "dave", "--question", "Q1",
                    "--question", "Q2", "--no-regrade", input="p\n12\nclose enough\nq\n")
    assert "1 decision recorded" in result.output
    [kept] = parse_overrides((out / "overrides.toml").read_text(encoding="utf-8"),
                             load_assignment())
    assert (kept.submission, kept.question, kept.verdict, kept.score, kept.comment) == (
        "dave", "Q1", "partial", 12, "close enough")
    assert kept.files == json.loads((out / "state" / "rows" / "dave.json").read_text())["files"]


def _block(text, heading):
    """The indented lines under ``heading`` (a line of its own) in ``text``."""
    lines = text.splitlines()
    start = lines.index(heading) + 1
    width = len(heading) - len(heading.lstrip()) + 2
    block = []
    for line in lines[start:]:
        if not line.startswith(" " * width):
            break
        block.append(line[width:])
    return block


def test_review_shows_the_answer_and_expected_matrix_in_2d_as_the_text_report(graded,
                                                                             expected):
    import sympy as sp

    from autograder.report.render import _pretty

    _, out = graded
    shown = graspgrade("review", out, "--submission", "dave", "--question", "Q1",
                       "--no-regrade", input="s\n").output
    assert "(LaTeX)" not in shown and "…" not in shown
    answer, shown_expected = _block(shown, "  answer:"), _block(shown, "  expected:")
    for matrix in (answer, shown_expected):  # 6x6, rows of fractions: a line per row at least
        assert matrix[0].startswith("⎡") and matrix[-1].startswith("⎣") and len(matrix) > 6
    # Q1's answer as it was compared (dave's holds link = 1), printed by the report's filter
    compared = expected.answer("Q1", "answer").subs(sp.Symbol("link"), 1)
    assert [line.rstrip() for line in shown_expected] == \
        [line.rstrip() for line in _pretty(compared).splitlines()]


def test_review_without_the_batchs_values_shows_the_reports_latex(graded, tmp_path):
    _, out = copy_of_batch(*graded, tmp_path)
    path = out / "state" / "values" / "dave.json"
    values = json.loads(path.read_text(encoding="utf-8"))
    del values["Q1"]  # as an older graspgrade kept them: not at all
    values["Q2"][0]["answer"] = ["Nope", 1]  # a damaged tree
    path.write_text(json.dumps(values), encoding="utf-8")
    shown = graspgrade("review", out, "--submission", "dave", "--question", "Q1", "--question",
                       "Q2", "--no-regrade", input="s\ns\n").output
    q1_shown, q2_shown = shown.split("dave · Q2")
    report = json.loads((out / "reports" / "dave.json").read_text(encoding="utf-8"))
    assert f"answer (LaTeX):   {report['questions'][0]['answer'][:40]}" in q1_shown
    assert "(not shown: unknown or malformed node 'Nope')" in q2_shown
    assert "(LaTeX)" not in q2_shown and "    ⎡" in q2_shown  # its expected value still


def test_review_counts_the_submissions_it_grades_again_as_its_line_does(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    result = graspgrade("review", out, "--submission", "pat", "--question", "Q4r", "--verdict",
                        "correct")
    assert "4 submissions, 3 unchanged since the last run: grading 1" in result.stderr
    assert "[1/1] pat: " in result.stderr and "/4]" not in result.stderr
    assert "applied: 1 submission graded again" in result.stdout


@pytest.mark.parametrize("args, complaint", [
    (("--question", "Q1"), "--question needs --submission"),
    (("--submission", "nobody"), "no submission 'nobody'"),
    (("--submission", "dave", "--question", "Q7"), "no question Q7"),
    (("--submission", "dave", "--verdict", "correct"), "give --submission and --question"),
    (("--submission", "dave", "--question", "Q1", "--score", "50"), "outside 0..20"),
])
def test_review_refuses_what_it_cannot_do_with_the_reason(graded, tmp_path, args, complaint):
    folder, out = copy_of_batch(*graded, tmp_path)
    result = graspgrade("review", out, *args, code=2 if "--verdict" in args else 1)
    assert complaint in result.output and "Traceback" not in result.output


def test_review_of_a_folder_that_is_no_batch_says_so(tmp_path):
    result = graspgrade("review", tmp_path, code=1)
    assert "holds no batch output" in result.output


def test_feedback_copies_hold_no_expected_value(graded):
    _, out = graded
    for name in ("doejohn_23456", "dave", "pat"):
        student = (out / "feedback" / f"{name}.md").read_text(encoding="utf-8")
        html = (out / "feedback" / f"{name}.html").read_text(encoding="utf-8")
        assert student.replace("Not the expected answer", "").lower().count("expected") == 0
        assert "Expected" not in html.replace("Not the expected answer", "")
        assert "the factor is" not in student
    assert "Expected" in (out / "reports" / "pat.md").read_text(encoding="utf-8")


def test_export_takes_the_batch_grades_with_the_canvas_id(graded):
    _, out = graded
    result = graspgrade("export", out, "--to", "canvas", "--column", "Week 3 (12345)")
    lines = result.stdout.splitlines()
    assert lines[0] == "Student,ID,SIS User ID,SIS Login ID,Section,Week 3 (12345)"
    assert "doejohn,23456,,,,20" in lines


def test_a_notebook_hand_in_is_shown_as_it_ran_beside_its_report(graded):
    _, out = graded
    page = (out / "reports" / "nora.notebook.html").read_text(encoding="utf-8")
    assert "my radius is ready: 4242" in page and "Content-Security-Policy" in page
    assert 'href="nora.notebook.html"' in (out / "reports" / "nora.html").read_text(
        encoding="utf-8")
    assert "notebook" not in (out / "feedback" / "nora.html").read_text(encoding="utf-8")
    assert not (out / "reports" / "dave.notebook.html").exists()


# ----------------------------------------------------------------------------- late work

@pytest.fixture(scope="module")
def late_class(tmp_path_factory):
    """Bob's Canvas file is marked late, and the assignment takes 10% a day: with no upload
    time, his penalty is a person's to decide."""
    root = tmp_path_factory.mktemp("late")
    folder = root / "downloads"
    folder.mkdir()
    shutil.copy(COURSE / "q1_only" / "Kb_left-finger.py",
                folder / "bob_late_3_30_Kb_left-finger.py")
    shutil.copy(SAMPLES / "dave_paper_notation.py", folder / "dave.py")
    assignment = root / "assignment.toml"
    assignment.write_text((SAMPLES.parent / "assignment.toml").read_text(encoding="utf-8")
                          + LATE_POLICY,
                          encoding="utf-8")
    out = root / "out"
    result = graspgrade("batch", folder, "--out", out, "--assignment", assignment)
    return folder, out, result


def test_a_late_penalty_to_decide_is_said_at_the_end_of_the_batch(late_class):
    _, out, result = late_class
    assert "note: 1 late penalty to decide: bob_3" in result.stderr
    assert f"decide them with `graspgrade review {out}`" in result.stderr
    assert gradebook_rows(out)["bob_3"]["notes"].endswith("late penalty to decide by hand")


def test_a_late_penalty_is_decided_in_review_and_reaches_the_gradebook(late_class, tmp_path):
    folder, out = copy_of_batch(*late_class[:2], tmp_path)
    walked = graspgrade("review", out, input="x\n15\ntwo days late\n")
    assert "bob_3 · late penalty" in walked.output and "marked late by Canvas" in walked.output
    assert "a number from 0 to 100" in walked.output  # "x" was asked again
    assert "recorded: bob_3 late penalty: 15 points taken" in walked.output
    bob = gradebook_rows(out)["bob_3"]
    assert (bob["penalty"], bob["total"]) == ("15", "5")  # 20 for Q1, less 15
    assert "course staff decided to take 15 points (two days late)" in bob["notes"]
    canvas = graspgrade("export", out, "--to", "canvas", "--column", "W (1)").stdout
    assert "bob,3,,,,5" in canvas.splitlines()
    assert "Nothing to review" in graspgrade("review", out).output


def test_a_penalty_is_recorded_with_flags_and_checked(late_class, tmp_path):
    folder, out = copy_of_batch(*late_class[:2], tmp_path)
    refused = graspgrade("review", out, "--submission", "bob_3", "--penalty", "150", code=1)
    assert "penalty 150 is outside 0..100" in refused.output
    graspgrade("review", out, "--submission", "bob_3", "--penalty", "10", "--no-regrade")
    policy = load_assignment(late_class[1].parent / "assignment.toml")
    [made] = parse_overrides((out / "overrides.toml").read_text(encoding="utf-8"), policy)
    assert (made.submission, made.question, made.penalty) == ("bob_3", "", 10)


def test_a_rerun_without_assignment_keeps_the_one_the_folder_was_graded_with(late_class,
                                                                           tmp_path):
    folder, out = copy_of_batch(*late_class[:2], tmp_path)
    rerun = graspgrade("batch", folder, "--out", out)
    assert "as the last batch into" in rerun.stderr and "assignment.toml" in rerun.stderr
    assert "0 graded now" in rerun.output  # nothing changed: the same assignment
    assert "late penalty to decide by hand" in gradebook_rows(out)["bob_3"]["notes"]


def test_review_walks_stale_decisions_and_finds_submissions_by_a_near_name(graded, tmp_path):
    folder, out = copy_of_batch(*graded, tmp_path)
    graspgrade("review", out, "--submission", "dave", "--question", "q1", "--score", "10")
    with (folder / "dave.py").open("a", encoding="utf-8") as script:
        script.write("\n# edited after the decision\n")
    rerun = graspgrade("batch", folder, "--out", out)
    assert "1 decision is stale (the files changed since): dave Q1" in rerun.stderr
    walked = graspgrade("review", out, "--submission", "dave", input="s\n")
    assert "dave · Q1" in walked.output
    near = graspgrade("review", out, "--submission", "doejohn", code=1)
    assert "did you mean doejohn_23456?" in near.output


def test_the_gradebooks_notes_end_a_comment_once_and_count_in_the_singular():
    from autograder.course.gradebook import Row, notes, waiting

    decided = {"verdict": "correct", "score": 20, "comment": "sign convention accepted.",
               "by": "tara", "at": "2026-12-13", "graded": {"verdict": "incorrect", "score": 0}}
    row = Row("amy", "amy", 20, 100, "needs-review", questions={
        "Q1": {"score": 20, "verdict": "correct", "override": decided},
        "Q3": {"score": 20, "verdict": "correct", "override": decided}},
        stale=["Q2"], penalty=None)
    said = "; ".join(notes(row))
    assert "accepted; Q3: overridden" in said and ".;" not in said and ".." not in said
    unmatched = [Override("zed", "Q1", "correct", 20)]
    assert waiting([row], unmatched) == [
        "1 submission needs review: amy",
        "1 decision is stale (the files changed since): amy Q2",
        "1 late penalty to decide: amy",
        "1 decision in overrides.toml names no submission of this batch: zed (Q1)"]
    two = waiting([row, Row("bob", "bob", 0, 100, "needs-review")], unmatched * 2)
    assert two[0] == "2 submissions need review: amy, bob"
    assert two[-1].startswith("2 decisions in overrides.toml name no submission")
