"""`graspgrade grade`, `check` and `demo` as a TA and a student run them."""

import json
import re

from click.testing import CliRunner

from autograder.cli.main import main
from conftest import FIXTURES

ONE_FINGER = str(FIXTURES / "mistakes" / "one_finger.py")


def run(*args: str):
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result.output


def test_json_report_follows_the_contract():
    report = json.loads(run("grade", ONE_FINGER, "--format", "json"))
    assert set(report) == {"submission", "score", "max_score", "questions", "errors",
                           "notices", "figures"}
    assert report["submission"] == "one_finger" and report["max_score"] == 100
    q1 = report["questions"][0]
    assert set(q1) == {"id", "title", "verdict", "score", "max_score", "mistakes", "source",
                       "reading", "feedback", "answer", "expected", "first_wrong_step",
                       "override", "figures", "written", "bonus"}
    assert q1["override"] is None and report["notices"] == [] and report["figures"] == []
    assert q1["written"] is None and q1["figures"] == []
    assert q1["verdict"] == "incorrect" and q1["mistakes"] == ["one-finger"]
    assert q1["source"] == {"file": "one_finger.py", "name": "Kbtotal", "cell": None}
    assert q1["expected"] is None and q1["answer"].startswith("\\left[")
    assert [q["id"] for q in report["questions"]] == ["Q1", "Q2", "Q3", "Q4", "Q4r", "Q5"]
    assert [q["bonus"] for q in report["questions"]] == [False] * 5 + [True]
    assert sum(q["max_score"] for q in report["questions"][:5]) == report["max_score"]


def test_reveal_shows_expected_answers_only_when_asked():
    revealed = json.loads(run("grade", ONE_FINGER, "--format", "json", "--reveal"))
    assert "link" in revealed["questions"][0]["expected"]
    assert "   expected " in run("grade", ONE_FINGER, "--reveal")
    assert "   expected " not in run("grade", ONE_FINGER)


def test_check_never_shows_the_reference():
    text = run("check", ONE_FINGER)
    assert "Self-check" in text and "[one-finger]" in text
    assert "   expected " not in text and "expected:" not in text
    assert "2*kc*w**2" not in text  # the right (1,1)..(6,6) entries are not printed


def test_reports_render_in_every_format(tmp_path):
    for fmt in ("text", "md", "html", "json"):
        out = tmp_path / f"r.{fmt}"
        assert "one_finger: 0 / 100" in run("grade", ONE_FINGER, "--format", fmt, "--out",
                                            str(out))
        assert out.stat().st_size > 500
    html = (tmp_path / "r.html").read_text(encoding="utf-8")
    assert "<math" in html and "one-finger" in html
    assert not re.search(r"(src|href)=\"(https?:)?//", html)  # nothing loaded from a network
    md = (tmp_path / "r.md").read_text(encoding="utf-8")
    assert "| Q1 — " in md and "```math" in md


def test_a_failing_submission_still_exits_zero():
    result = CliRunner().invoke(main, ["grade", str(FIXTURES / "broken" / "syntax_error.py")])
    assert result.exit_code == 0 and "syntax" in result.output
    assert "Traceback" not in result.output.replace("(most recent call last, your code", "")


def test_a_missing_path_is_a_usage_error():
    result = CliRunner().invoke(main, ["grade", "/no/such/submission.py"])
    assert result.exit_code == 2 and "does not exist" in result.output


def test_an_internal_failure_is_one_line_not_a_traceback(monkeypatch):
    import autograder.cli.grading

    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(autograder.cli.grading, "run_pipeline", broken)
    result = CliRunner().invoke(main, ["grade", ONE_FINGER])
    assert result.exit_code == 1
    assert "internal error (RuntimeError: disk on fire)" in result.output
    assert "Traceback" not in result.output


def test_demo_grades_the_samples_and_writes_their_reports(tmp_path):
    text = run("demo", "--out", str(tmp_path))
    assert "Reports (html, md, json, txt) written to" in text
    reports = sorted(p.name for p in tmp_path.glob("*.json"))
    assert len(reports) >= 4
    scores = {p.stem: json.loads(p.read_text(encoding="utf-8"))["score"]
              for p in tmp_path.glob("*.json")}
    assert max(scores.values()) == 110 and min(scores.values()) < 50  # 100 and the bonus
