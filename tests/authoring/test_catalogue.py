"""Reference answers come from a cache that is rebuilt exactly when it is stale."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import sympy as sp

from autograder.authoring import catalogue as ex
from autograder.authoring.cachekey import cache_path, is_cached
from reference.grasp import example2


def cached_copy(assignment, folder):
    """The run's own cache of ``assignment``'s answers (the ``expected`` fixture builds it),
    copied into ``folder``: building it again takes seconds."""
    source, _ = cache_path(assignment)
    return Path(shutil.copyfile(source, folder / source.name))


def test_cache_is_built_once_then_loaded(tmp_path, assignment, monkeypatch):
    first = ex.load_catalogue(assignment, tmp_path)
    files = list(tmp_path.glob("week3-*.json"))
    assert len(files) == 1
    monkeypatch.setattr(ex, "build_cache", lambda a: (_ for _ in ()).throw(AssertionError))
    second = ex.load_catalogue(assignment, tmp_path)  # would raise if it recomputed
    assert second.answer("Q1", "answer") == first.answer("Q1", "answer")


def test_a_corrupt_or_stale_cache_is_recomputed(tmp_path, assignment, expected):
    path = cached_copy(assignment, tmp_path)
    path.write_text("{not json", encoding="utf-8")
    assert ex.load_catalogue(assignment, tmp_path).answer("Q4r", "answer") == example2.w
    document = json.loads(path.read_text(encoding="utf-8"))
    document["key"] = "old"
    document["answers"]["Q4r/answer"] = ["Integer", "5"]
    path.write_text(json.dumps(document), encoding="utf-8")
    assert ex.load_catalogue(assignment, tmp_path).answer("Q4r", "answer") == example2.w


def test_whether_the_cache_is_there_and_current_is_known_without_sympy(tmp_path, assignment,
                                                                       expected):
    assert not is_cached(assignment, tmp_path)
    path = cached_copy(assignment, tmp_path)
    assert is_cached(assignment, tmp_path)
    document = json.loads(path.read_text(encoding="utf-8"))
    path.write_text(json.dumps({**document, "key": "old"}), encoding="utf-8")
    assert not is_cached(assignment, tmp_path)
    path.write_text("{not json", encoding="utf-8")
    assert not is_cached(assignment, tmp_path)
    cached_copy(assignment, tmp_path)
    script = ("import sys; from pathlib import Path; "
              "from autograder.authoring.assignment import load_assignment; "
              "from autograder.authoring.cachekey import is_cached; "
              f"print(is_cached(load_assignment(), Path({str(tmp_path)!r})), "
              "'sympy.core' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True).stdout.split() == ["True", "False"]


def test_cached_answers_equal_the_reference_computation(expected):
    assert expected.answer("Q3", "answer") == example2.q3_geometric_stiffness().answer
    assert expected.answer("Q5", "min_fingers") == 6


def test_catalog_holds_each_mistake_and_each_finger(expected):
    codes = {c for e in expected.catalog("Q4", "answer") for c in e.codes}
    assert {"one-finger", "paper-typo", "transposed-deltaA", "rolling-sign",
            "twist-order"} <= codes
    lefts = [e for e in expected.catalog("Q1", "answer") if e.codes == ("one-finger",)]
    assert len(lefts) == 2  # the left finger's term and the right finger's term
    assert sum((e.value for e in lefts), sp.zeros(6, 6)).applyfunc(sp.cancel) == \
        expected.answer("Q1", "answer").applyfunc(sp.cancel)


def test_the_singular_variant_is_recorded_as_a_failure(expected):
    assert "singular" in expected.failures["Q2/answer"]["no-tip-compliance"]
