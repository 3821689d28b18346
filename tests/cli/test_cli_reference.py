"""`graspgrade reference` and `graspgrade fingers` print what README promises."""

import json

from click.testing import CliRunner

from autograder.cli.main import main


def run(*args: str) -> str:
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result.output


def test_reference_json_lists_the_six_answers_with_link_general():
    items = json.loads(run("reference", "--format", "json"))
    assert [i["id"] for i in items] == ["Q1", "Q2", "Q3", "Q4", "Q4r", "Q5"]
    assert all(set(i) >= {"id", "sympy", "latex"} for i in items)
    assert "link" in items[0]["sympy"] and items[4]["sympy"] == "w"
    assert items[5]["parts"]["min_fingers"] == "6"


def test_reference_text_and_latex_render():
    assert "Q4r" in run("reference") and "link = 1" in run("reference")
    assert "\\frac" in run("reference", "--format", "latex")


def test_fingers_json_rows():
    rows = json.loads(run("fingers", "--format", "json"))
    assert set(rows[0]) == {"fingers", "dimension", "a", "b", "c", "feasible"}
    assert {"fingers": 5, "dimension": 6, "a": 20, "b": 21, "c": -1, "feasible": False} in rows
    hard = json.loads(run("fingers", "--contact", "hard", "--max-fingers", "7",
                          "--format", "json"))
    assert max(r["fingers"] for r in hard) == 7


def test_fingers_text_shows_table_iii_and_the_geometry_caveat():
    text = run("fingers", "--coupling", "intra")
    assert "Fewest fingers for a full 6x6 Ko: 3" in text
    assert "rank" in run("fingers")


def test_bad_options_get_a_usage_message_not_a_traceback():
    result = CliRunner().invoke(main, ["fingers", "--contact", "glue"])
    assert result.exit_code == 2 and "Invalid value" in result.output
