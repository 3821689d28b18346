"""`graspgrade export`: the batch's grades.json as files Canvas and Gradescope import."""

import csv
import io
import json

from click.testing import CliRunner

from autograder.cli.main import main

HOSTILE = "=cmd|' /C calc'!A0"
TITLE = "Grasp stiffness (Cutkosky & Kao 1989, Example 2)"
CANVAS_COLUMNS = ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]


def question(score, verdict="correct", overridden=False):
    return {"score": score, "verdict": verdict, "mistakes": [], "overridden": overridden}


def row(submission, name, ids, total, **extra):
    base = {"submission": submission, "student": f"{name} ({submission})", "name": name,
            "ids": ids, "total": total, "raw_total": total, "max": 100.0,
            "status": "graded", "late": False, "penalty": 0.0,
            "questions": {"Q1": question(min(total, 20.0)), "Q2": question(total - 20.0)},
            "warnings": []}
    return base | extra


def gradebook(*rows):
    return {"format": 1, "assignment": TITLE, "max_score": 100.0,
            "questions": [{"id": "Q1", "title": "Direct stiffness Kb", "points": 20.0},
                          {"id": "Q2", "title": "Grasp stiffness Kg", "points": 80.0}],
            "rows": list(rows)}


DOE = row("doejohn_23456", "doejohn", {"canvas": "23456"}, 75.0, raw_total=80.0,
          late=True, penalty=5.0,
          warnings=["graded Kb_left-finger-1.py, the newest of 2 versions"])
ROE = row("roejane_34567", "roejane", {"canvas": "34567", "sid": "S-2"}, 100.0)
EVIL = row("evil_45678", HOSTILE, {"canvas": "45678"}, 60.0)
COMMA = row("submission_101", "Smith, Ann\nB.", {"email": "ann@uni.edu", "sid": "4242"},
            90.0)
NOBODY = row("stray", "stray", {}, 40.0)
CLASS = gradebook(DOE, ROE, EVIL, COMMA, NOBODY)


def export(tmp_path, book, *args, code=0):
    (tmp_path / "out").mkdir(exist_ok=True)
    (tmp_path / "out" / "grades.json").write_text(json.dumps(book), encoding="utf-8")
    result = CliRunner().invoke(main, ["export", str(tmp_path / "out"), *args])
    assert result.exit_code == code, result.output
    return result


def table(text):
    return list(csv.reader(io.StringIO(text)))


def canvas_roster(tmp_path, *students, column="Week 3 (12345)", points="100"):
    """A Canvas gradebook export: a Points Possible row and an extra assignment column."""
    lines = [[*CANVAS_COLUMNS, "Quiz 1 (111)", column],
             ["    Points Possible", "", "", "", "", "10", points],
             *[[*s, "9", ""] for s in students],
             ["Student, Test", "999999", "", "", "Section A", "", ""]]
    path = tmp_path / "canvas.csv"
    path.write_text("\ufeff" + "".join(",".join(f'"{c}"' for c in line) + "\r\n"
                                       for line in lines), encoding="utf-8")
    return str(path)


# ----------------------------------------------------------------------------- Canvas

def test_canvas_file_has_canvas_import_columns_and_one_row_per_matched_student(tmp_path):
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)")
    rows = table(result.stdout)
    assert rows[0] == [*CANVAS_COLUMNS, "Week 3 (12345)"]
    assert [r[1] for r in rows[1:]] == ["23456", "34567", "45678"]
    assert rows[1] == ["doejohn", "23456", "", "", "", "75"]
    assert all(len(r) == 6 for r in rows)


def test_canvas_score_is_the_final_total_after_the_late_penalty(tmp_path):
    result = export(tmp_path, gradebook(DOE), "--to", "canvas", "--column", "Week 3 (12345)")
    assert table(result.stdout)[1][5] == "75"
    assert "late penalty is already taken" in result.stderr


def test_canvas_points_possible_row_only_for_a_new_assignment(tmp_path):
    new = table(export(tmp_path, CLASS, "--to", "canvas").stdout)
    assert new[0][5] == TITLE
    assert new[1] == ["    Points Possible", "", "", "", "", "100"]
    existing = table(export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)")
                     .stdout)
    assert all("Points Possible" not in r[0] for r in existing)


def test_canvas_without_column_says_a_new_assignment_is_made(tmp_path):
    result = export(tmp_path, CLASS, "--to", "canvas")
    assert "Canvas will create a new assignment" in result.stderr
    assert TITLE in result.stderr


def test_canvas_column_without_an_id_is_warned(tmp_path):
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3")
    assert "has no assignment id" in result.stderr


def test_canvas_row_without_canvas_id_is_left_out_and_said(tmp_path):
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)")
    assert "stray" not in result.stdout and "submission_101" not in result.stdout
    assert "left out stray: no Canvas user id" in result.stderr
    assert "left out submission_101: no Canvas user id" in result.stderr


def test_canvas_hostile_name_is_not_a_formula(tmp_path):
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)")
    evil = next(r for r in table(result.stdout) if r[1] == "45678")
    assert evil[0] == "'" + HOSTILE
    assert not any(cell.startswith(("=", "+", "-", "@")) for r in table(result.stdout)
                   for cell in r)


def test_canvas_name_that_reads_as_points_possible_is_blanked(tmp_path):
    trick = row("trick_56789", "Points Possible", {"canvas": "56789"}, 100.0)
    result = export(tmp_path, gradebook(trick), "--to", "canvas", "--column", "W (1)")
    assert table(result.stdout)[1] == ["", "56789", "", "", "", "100"]
    assert "name blanked" in result.stderr


def test_canvas_roster_fills_names_sis_ids_and_sections_by_canvas_id(tmp_path):
    roster = canvas_roster(tmp_path, ["Doe, John", "23456", "S-1", "jdoe", "Section A"],
                           ["Roe, Jane", "34567", "S-2", "jroe", "Section B"],
                           ["Evil, Eve", "45678", "S-3", "eevil", "Section A"])
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)",
                    "--roster", roster)
    rows = table(result.stdout)
    assert rows[1:4] == [["Doe, John", "23456", "S-1", "jdoe", "Section A", "75"],
                         ["Roe, Jane", "34567", "S-2", "jroe", "Section B", "100"],
                         ["Evil, Eve", "45678", "S-3", "eevil", "Section A", "60"]]


def test_canvas_roster_matches_a_row_without_canvas_id_by_sis_id(tmp_path):
    roster = canvas_roster(tmp_path, ["Smith, Ann", "11111", "4242", "asmith", "Section C"])
    result = export(tmp_path, gradebook(COMMA), "--to", "canvas", "--column", "W (1)",
                    "--roster", roster)
    assert table(result.stdout)[1] == ["Smith, Ann", "11111", "4242", "asmith", "Section C",
                                       "90"]


def test_canvas_roster_reports_strangers_and_omits_students_without_submission(tmp_path):
    roster = canvas_roster(tmp_path, ["Doe, John", "23456", "S-1", "jdoe", "Section A"],
                           ["Absent, Al", "77777", "S-7", "aabsent", "Section A"])
    result = export(tmp_path, gradebook(DOE, ROE), "--to", "canvas", "--column",
                    "Week 3 (12345)", "--roster", roster)
    ids = [r[1] for r in table(result.stdout)[1:]]
    assert ids == ["23456", "34567"]  # the stranger is kept by id; the absent one is not 0
    assert "roejane_34567 (Canvas user 34567) is not in the roster" in result.stderr
    assert "left out 1 roster student with no submission" in result.stderr
    assert "Absent, Al" in result.stderr and "Student, Test" not in result.stderr


def test_canvas_roster_points_differing_from_the_maximum_are_warned(tmp_path):
    roster = canvas_roster(tmp_path, ["Doe, John", "23456", "S-1", "jdoe", "A"], points="10")
    result = export(tmp_path, gradebook(DOE), "--to", "canvas", "--column", "Week 3 (12345)",
                    "--roster", roster)
    assert "is worth 10 points in Canvas, but these scores are out of 100" in result.stderr


def test_canvas_two_submissions_of_one_student_are_both_left_out(tmp_path):
    again = row("doejohn_23456.zip", "doejohn", {"canvas": "23456"}, 10.0)
    result = export(tmp_path, gradebook(DOE, again, ROE), "--to", "canvas", "--column", "W (1)")
    assert [r[1] for r in table(result.stdout)[1:]] == ["34567"]
    assert "left out doejohn_23456, doejohn_23456.zip: all are Canvas user 23456" \
        in result.stderr


def test_submissions_still_needing_review_are_left_out_until_decided(tmp_path):
    waiting = row("wait_88888", "wait", {"canvas": "88888"}, 20.0, status="needs-review",
                  questions={"Q1": question(20.0), "Q2": question(0.0, "needs-review")})
    decided = row("done_99999", "done", {"canvas": "99999"}, 90.0, status="needs-review",
                  questions={"Q1": question(20.0), "Q2": question(70.0, "needs-review", True)})
    result = export(tmp_path, gradebook(waiting, decided), "--to", "canvas", "--column", "W (1)")
    assert [r[1] for r in table(result.stdout)[1:]] == ["99999"]
    assert "left out 1 submission still needing a person: wait_88888 (needs review)" \
        in result.stderr


def waiting_row(submission, name, ids):
    return row(submission, name, ids, 20.0, status="needs-review",
               questions={"Q1": question(20.0), "Q2": question(0.0, "needs-review")})


def test_canvas_roster_students_waiting_for_review_are_not_said_to_have_no_submission(
        tmp_path):
    roster = canvas_roster(tmp_path, ["Doe, John", "23456", "S-1", "jdoe", "A"],
                           ["Chen, Li", "11111", "S-11", "lchen", "A"],
                           ["Gojkovic, Marko", "22222", "S-22", "mgojkovic", "B"],
                           ["Nobody, Ann", "33333", "S-33", "anobody", "B"])
    chen = waiting_row("chenli_11111", "chenli", {"canvas": "11111"})
    marko = waiting_row("submission_9", "Marko Gojkovic", {"sid": "S-22"})  # by SIS id
    result = export(tmp_path, gradebook(DOE, chen, marko), "--to", "canvas", "--column",
                    "Week 3 (12345)", "--roster", roster)
    assert [r[1] for r in table(result.stdout)[1:]] == ["23456"]
    assert ("note: left out 1 roster student with no submission (their LMS grade stays as it "
            "is): Nobody, Ann\n") in result.stderr
    assert ("note: left out 2 roster students whose submission still needs a person: "
            "Chen, Li; Gojkovic, Marko\n") in result.stderr


def test_canvas_roster_student_claimed_by_two_submissions_is_not_said_to_have_none(tmp_path):
    roster = canvas_roster(tmp_path, ["Doe, John", "23456", "S-1", "jdoe", "A"])
    again = row("doejohn_23456.zip", "doejohn", {"canvas": "23456"}, 10.0)
    result = export(tmp_path, gradebook(DOE, again), "--to", "canvas", "--column", "W (1)",
                    "--roster", roster)
    assert "all are Canvas user 23456" in result.stderr
    assert "roster student" not in result.stderr


# ----------------------------------------------------------------------------- Gradescope

def test_gradescope_file_is_keyed_by_email_else_sid(tmp_path):
    by_sid = row("submission_102", "Li Wei", {"sid": "5151"}, 55.0)
    result = export(tmp_path, gradebook(COMMA, by_sid), "--to", "gradescope")
    rows = table(result.stdout)
    assert rows[0] == ["Name", "SID", "Email", "Score"]
    assert rows[1:] == [["Smith, Ann B.", "4242", "ann@uni.edu", "90"],
                        ["Li Wei", "5151", "", "55"]]


def test_gradescope_rows_without_email_or_sid_are_left_out_and_said(tmp_path):
    result = export(tmp_path, CLASS, "--to", "gradescope")
    assert len(table(result.stdout)) == 3  # header, Ann (email) and Jane (sid)
    for lost in ("doejohn_23456", "evil_45678", "stray"):
        assert f"left out {lost}: no email or SID" in result.stderr


def test_gradescope_name_with_comma_and_newline_stays_one_cell_on_one_line(tmp_path):
    result = export(tmp_path, gradebook(COMMA), "--to", "gradescope")
    assert result.stdout.count("\n") == 2
    assert table(result.stdout)[1][0] == "Smith, Ann B."


def test_gradescope_roster_fills_email_and_sid_by_id_or_name(tmp_path):
    roster = tmp_path / "roster.csv"
    roster.write_text("First Name,Last Name,SID,Email,Role,Sections\n"
                      "Li,Wei,5151,li@uni.edu,Student,\n"
                      "Ann,Smith,4242,ann@uni.edu,Student,\n"
                      "Omar,Haddad,6161,omar@uni.edu,Student,\n"
                      "Tess,Teacher,,tess@uni.edu,Instructor,\n", encoding="utf-8")
    by_sid = row("submission_102", "Li Wei", {"sid": "5151"}, 55.0)
    by_name = row("submission_103", "omar  HADDAD", {}, 70.0)
    result = export(tmp_path, gradebook(by_sid, by_name), "--to", "gradescope",
                    "--roster", str(roster))
    assert table(result.stdout)[1:] == [["Li Wei", "5151", "li@uni.edu", "55"],
                                        ["Omar Haddad", "6161", "omar@uni.edu", "70"]]
    assert "left out 1 roster student with no submission" in result.stderr
    assert "Ann Smith" in result.stderr and "Tess" not in result.stderr


def test_gradescope_roster_students_waiting_for_review_are_counted_apart(tmp_path):
    roster = tmp_path / "roster.csv"
    roster.write_text("Name,SID,Email,Role\n"
                      "\"Chen, Li\",11,li@uni.edu,Student\n"
                      "\"Gojkovic, Marko\",22,marko@uni.edu,Student\n"
                      "\"Nobody, Ann\",33,ann@uni.edu,Student\n"
                      "\"Wei, Bo\",44,bo@uni.edu,Student\n", encoding="utf-8")
    chen = waiting_row("submission_1", "Li Chen", {"email": "LI@uni.edu"})
    marko = waiting_row("submission_2", "Marko Gojkovic", {})  # by name, Last, First
    bo = row("submission_3", "Bo Wei", {"sid": "44"}, 80.0)
    result = export(tmp_path, gradebook(chen, marko, bo), "--to", "gradescope",
                    "--roster", str(roster))
    assert table(result.stdout)[1:] == [["Wei, Bo", "44", "bo@uni.edu", "80"]]
    assert ("note: left out 1 roster student with no submission (their LMS grade stays as it "
            "is): Nobody, Ann\n") in result.stderr
    assert ("note: left out 2 roster students whose submission still needs a person: "
            "Chen, Li; Gojkovic, Marko\n") in result.stderr


# ----------------------------------------------------------------------------- csv

def test_csv_sheet_has_every_submission_with_ids_penalty_and_questions(tmp_path):
    rows = table(export(tmp_path, CLASS, "--to", "csv").stdout)
    assert rows[0] == ["submission", "student", "name", "canvas_id", "sid", "email", "total",
                       "raw_total", "penalty", "max", "late", "status", "Q1 score",
                       "Q1 verdict", "Q2 score", "Q2 verdict", "overridden", "warnings"]
    assert len(rows) == 1 + len(CLASS["rows"])
    assert rows[1] == ["doejohn_23456", "doejohn (doejohn_23456)", "doejohn", "23456", "", "",
                       "75", "80", "5", "100", "yes", "graded", "20", "correct", "55",
                       "correct", "", "graded Kb_left-finger-1.py, the newest of 2 versions"]
    ann = next(r for r in rows if r[0] == "submission_101")
    assert ann[2] == "Smith, Ann B." and ann[4:6] == ["4242", "ann@uni.edu"]
    evil = next(r for r in rows if r[0] == "evil_45678")
    assert evil[2] == "'" + HOSTILE


def test_csv_sheet_lists_overridden_questions(tmp_path):
    fixed = row("fix_1", "fix", {}, 90.0, questions={"Q1": question(20.0),
                                                     "Q2": question(70.0, "partial", True)})
    rows = table(export(tmp_path, gradebook(fixed), "--to", "csv").stdout)
    assert rows[1][rows[0].index("overridden")] == "Q2"


# ----------------------------------------------------------------------------- errors, --out

def test_missing_grades_json_is_one_clear_line(tmp_path):
    (tmp_path / "out").mkdir()
    result = CliRunner().invoke(main, ["export", str(tmp_path / "out"), "--to", "canvas"])
    assert result.exit_code == 1
    assert "has no grades.json: run `graspgrade batch FOLDER --out" in result.stderr
    assert "Traceback" not in result.output and result.stderr.count("\n") == 1


def test_malformed_json_is_one_clear_line(tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "grades.json").write_text('{"format": 1, "rows": [', encoding="utf-8")
    result = CliRunner().invoke(main, ["export", str(tmp_path / "out"), "--to", "csv"])
    assert result.exit_code == 1
    assert "grades.json is not valid JSON" in result.stderr
    assert result.stderr.count("\n") == 1


def test_wrong_shapes_in_grades_json_are_named(tmp_path):
    broken = gradebook(row("a", "a", {}, 10.0) | {"total": "ten"})
    assert "rows[0].total is not a number" in export(tmp_path, broken, "--to", "csv",
                                                     code=1).stderr
    assert "format 2" in export(tmp_path, gradebook() | {"format": 2}, "--to", "csv",
                                code=1).stderr
    nan = gradebook(row("a", "a", {}, 10.0) | {"total": float("nan")})
    assert "is not a number" in export(tmp_path, nan, "--to", "csv", code=1).stderr


def test_out_writes_the_file_atomically_and_prints_nothing_of_it(tmp_path, monkeypatch):
    import autograder.cli.course

    written = []
    real = autograder.cli.course.write_atomically
    monkeypatch.setattr(autograder.cli.course, "write_atomically",
                        lambda path, text: (written.append(path), real(path, text)))
    target = tmp_path / "canvas-import.csv"
    result = export(tmp_path, CLASS, "--to", "canvas", "--column", "Week 3 (12345)",
                    "--out", str(target))
    assert written == [target]
    assert table(target.read_text(encoding="utf-8"))[0][5] == "Week 3 (12345)"
    assert result.stdout == f"canvas: 3 students -> {target}\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_options_for_another_target_are_refused(tmp_path):
    assert "--column is for --to canvas" in export(tmp_path, CLASS, "--to", "csv", "--column",
                                                   "W (1)", code=2).stderr
