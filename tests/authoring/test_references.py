"""An assignment's own reference modules: found beside its toml, checked when it is read,
and keyed into the reference cache, so that an edit to them changes the next grade."""

import json

import pytest

from autograder.authoring.assignment import AssignmentError, load_assignment
from conftest import CONFINED, NEEDS_CONFINEMENT, graspgrade

TOML = '''
[assignment]
id = "tiny"
title = "A tiny assignment"
time_limit = 20

[[question]]
id = "A"
title = "The area of a square of side s"
points = 1
reference = "{reference}"
names = ["area"]
kind = "equation"
unknown = "s"
'''


def tiny(folder, reference="answers:area", body="return s**2"):
    """A one-question assignment in ``folder`` with its reference module beside it."""
    (folder / "assignment.toml").write_text(TOML.format(reference=reference), encoding="utf-8")
    (folder / "answers.py").write_text(
        "import sympy as sp\n\n\ndef area():\n    s = sp.Symbol('s')\n    " + body + "\n",
        encoding="utf-8")
    (folder / "work.py").write_text("import sympy as sp\ns = sp.Symbol('s')\narea = s**2\n",
                                    encoding="utf-8")
    return folder / "assignment.toml"


def verdict(toml, submission):
    report = json.loads(graspgrade("grade", submission, "--format", "json",
                                   "--assignment", toml).stdout)
    return report["questions"][0]["verdict"]


@pytest.mark.parametrize("reference", ["answers:area", "answers.py:area"])
def test_a_reference_module_beside_the_toml_is_found_by_name_or_file(tmp_path, reference):
    toml = tiny(tmp_path, reference)
    assert verdict(toml, tmp_path / "work.py") == "correct"


def test_editing_the_reference_module_changes_the_next_grade(tmp_path):
    toml = tiny(tmp_path)
    assert verdict(toml, tmp_path / "work.py") == "correct"
    (tmp_path / "answers.py").write_text(
        "import sympy as sp\n\n\ndef area():\n    return 2 * sp.Symbol('s')**2\n",
        encoding="utf-8")
    assert verdict(toml, tmp_path / "work.py") == "incorrect"  # not the cached answer


def test_a_helper_module_beside_it_is_imported_by_name_and_keyed_too(tmp_path):
    toml = tiny(tmp_path, body="return side_squared(s)")
    (tmp_path / "answers.py").write_text(
        "import sympy as sp\nfrom geometry import side_squared\n\n\ndef area():\n"
        "    return side_squared(sp.Symbol('s'))\n", encoding="utf-8")
    (tmp_path / "geometry.py").write_text("def side_squared(s):\n    return s**2\n",
                                          encoding="utf-8")
    assert verdict(toml, tmp_path / "work.py") == "correct"
    (tmp_path / "geometry.py").write_text("def side_squared(s):\n    return s**3\n",
                                          encoding="utf-8")
    assert verdict(toml, tmp_path / "work.py") == "incorrect"


@pytest.mark.parametrize("reference, complaint", [
    ("nowhere:area", "no module 'nowhere' beside"),
    ("missing.py:area", "there is no missing.py beside"),
])
def test_a_reference_that_is_not_there_is_refused_when_the_toml_is_read(tmp_path, reference,
                                                                       complaint):
    with pytest.raises(AssignmentError, match=f"question A: reference '{reference}': "
                                              f"{complaint}"):
        load_assignment(tiny(tmp_path, reference))


@pytest.mark.parametrize("reference, body, complaint", [
    ("answers:aera", "return s**2", "answers has no function 'aera'; did you mean 'area'?"),
    ("answers:area", "return s**2 +", "importing answers failed (SyntaxError"),
    ("answers:area", "import nonexistent_module", "computing it failed (ModuleNotFoundError"),
])
def test_a_reference_that_cannot_be_computed_is_an_assignment_error_naming_it(
        tmp_path, reference, body, complaint):
    toml = tiny(tmp_path, reference, body)
    result = graspgrade("grade", tmp_path / "work.py", "--assignment", toml, code=1)
    assert f"question A: reference '{reference}': " in result.output
    assert complaint in result.output and "internal error" not in result.output


@pytest.mark.skipif(not CONFINED, reason=NEEDS_CONFINEMENT)
def test_student_code_cannot_read_the_assignments_own_reference(tmp_path):
    toml = tiny(tmp_path)
    (tmp_path / "peek.py").write_text(
        f"try:\n    area = open({str(tmp_path / 'answers.py')!r}).read()[:30]\n"
        "except OSError as exc:\n    area = 'refused: ' + type(exc).__name__\n",
        encoding="utf-8")
    report = json.loads(graspgrade("grade", tmp_path / "peek.py", "--format", "json",
                                   "--assignment", toml).stdout)
    feedback = report["questions"][0]["feedback"]
    assert "refused: " in feedback and "import sympy" not in feedback, feedback
