"""Attacks on what an author writes: assignment.toml and handout.toml files that are broken,
mistyped or hostile.  Each is refused with one clear line naming the author's mistake (never
"a bug in graspgrade"), or warned about, and the handout writes nothing outside its folder.
"""

import shutil
from pathlib import Path

import pytest

from assignment import bundled
from autograder.authoring.assignment import AssignmentError, load_assignment
from conftest import graspgrade

WEEK5 = bundled()["week5"]
FOLDER = WEEK5.parent
TOML = WEEK5.read_text(encoding="utf-8")


def variant(tmp_path: Path, old: str, new: str) -> Path:
    assert old in TOML, old
    path = tmp_path / "assignment.toml"
    path.write_text(TOML.replace(old, new, 1), encoding="utf-8")
    return path


Q5_POINTS = 'points = 10\n  kind = "checked"'

BROKEN = {
    # each of these stops the CLI with "internal error (...); this is a bug in graspgrade"
    "kind-a-list": ('kind = "written"', 'kind = ["written"]'),
    "relation-a-list": ('relation = "negated"', 'relation = ["negated"]'),
    "part-points-text": ('points = 15\n  reference = "reference.rolling.questions:sphere_metric"',
                         'points = "ten"\n  reference = "reference.rolling.questions:sphere_metric"'),
    "partial-a-string": ("partial = { metric-without-cos = 0.5, sign-flipped = 0.5, "
                         "unnormalised-tangents = 0.25 }", 'partial = "half"'),
    "reference-a-builtin": ('reference = "reference.rolling.questions:circle_diameter"',
                            'reference = "os:getcwd"'),
    "time-limit-nan": ("time_limit = 60", "time_limit = nan"),
    # and each of these is accepted in silence, and grades wrongly
    "reveal-a-string": ("reveal = false", 'reveal = "no"'),      # bool("no"): answers shown
    "points-nan": (Q5_POINTS, 'points = nan\n  kind = "checked"'),  # "Score: nan / nan"
    "points-inf": (Q5_POINTS, 'points = inf\n  kind = "checked"'),  # "Score: inf / inf"
    "points-negative": (Q5_POINTS, 'points = -10\n  kind = "checked"'),
    "alias-not-a-name": ('R = ["R", "rho", "r", "radius"]', 'R = ["R", 5]'),
    "time-limit-negative": ("time_limit = 60", "time_limit = -1"),   # every file "exited"
    "time-limit-huge": ("time_limit = 60", "time_limit = 1e300"),   # every file "exited"
    "memory-zero": ("memory_limit_mb = 2048", "memory_limit_mb = 0"),
    "part-name-twice": ('name = "K"\n  title = "curvature K', 'name = "M"\n  title = "curvature K'),
    "heading-of-another-question": ('headings = ["Q3.3"]', 'headings = ["Q2.1"]'),
    "one-component": ('components = ["omegax_t", "omegay_t", "omegaz_t"]',
                      'components = ["omegax_t"]'),
    "prose-a-string": ("prose = true", 'prose = "yes"'),               # bool("yes")
    "part-name-a-number": ('name = "K"\n  title = "curvature K', 'name = 3\n  title = "curvature K'),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_a_broken_assignment_toml_is_refused_with_one_clear_line(tmp_path, case):
    old, new = BROKEN[case]
    path = variant(tmp_path, old, new)
    with pytest.raises(AssignmentError):
        load_assignment(path)


@pytest.mark.parametrize("case", ["kind-a-list", "partial-a-string", "reference-a-builtin"])
def test_the_cli_never_calls_an_authoring_mistake_a_bug_in_graspgrade(tmp_path, case):
    old, new = BROKEN[case]
    result = graspgrade("reference", "--assignment", variant(tmp_path, old, new), code=1)
    assert "internal error" not in result.output and "bug in graspgrade" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_a_switch_typo_is_warned_about_by_reference(tmp_path):
    """Pins: `reference` warns that a mistake can never be detected; a typo in a switch
    must not pass unnoticed (today only `reference` says so; `grade` is silent)."""
    path = variant(tmp_path, 'switch = "inward_normal"', 'switch = "outward_normal"')
    result = graspgrade("reference", "--assignment", path)
    assert "can never be detected" in result.output


def copy_week5(tmp_path: Path, old: str, new: str) -> Path:
    folder = tmp_path / "week5"
    shutil.copytree(FOLDER, folder)
    handout = folder / "handout" / "handout.toml"
    text = handout.read_text(encoding="utf-8")
    assert old in text, old
    handout.write_text(text.replace(old, new, 1), encoding="utf-8")
    return folder


def test_demo_reports_a_broken_handout_toml_as_the_authors_mistake(tmp_path):
    # `handout` says "master nope.py is missing from ..."; `demo` wraps the same
    # HandoutError as "internal error (...); this is a bug in graspgrade".
    folder = copy_week5(tmp_path, 'scripts = ["sphere_derivation.py", "rolling_sphere.py"]',
                        'scripts = ["nope.py"]')
    result = graspgrade("demo", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "nope.py" in result.output
    assert "internal error" not in result.output and "bug in graspgrade" not in result.output


def test_a_handout_notebook_that_is_not_a_name_is_refused_clearly(tmp_path):
    folder = copy_week5(tmp_path, 'notebook = "week5.ipynb"', "notebook = 5")
    result = graspgrade("handout", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "internal error" not in result.output and "notebook" in result.output


def test_a_scripts_string_is_not_read_letter_by_letter(tmp_path):
    # scripts = "rolling_sphere.py" (a string, not a list) says "master . is missing".
    folder = copy_week5(tmp_path, 'scripts = ["sphere_derivation.py", "rolling_sphere.py"]',
                        'scripts = "rolling_sphere.py"')
    result = graspgrade("handout", "--assignment", folder, "--out", tmp_path / "out", code=1)
    assert "master . is missing" not in result.output and "list" in result.output


def test_the_handout_writes_nothing_outside_its_out_folder(tmp_path):
    # notebook = "/some/where/escaped.ipynb" (or "../../../x.ipynb") in handout.toml is
    # written there, outside --out: `dest / spec.notebook` with no check of the name.
    target = tmp_path / "elsewhere" / "escaped.ipynb"
    target.parent.mkdir()
    folder = copy_week5(tmp_path, 'notebook = "week5.ipynb"', f'notebook = "{target}"')
    out = tmp_path / "out"
    from click.testing import CliRunner

    from autograder.cli.main import main

    CliRunner().invoke(main, ["handout", "--assignment", str(folder), "--out", str(out),
                              "--solutions"])
    escaped = list(tmp_path.rglob("escaped.ipynb"))
    assert all(out in p.parents or tmp_path / "out-solutions" in p.parents
               for p in escaped), escaped
