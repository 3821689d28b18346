"""The student kit: a sealed key that decides what the full grader decides, and holds no answer.

Parity is checked on every fixture and bundled sample (the shared ``corpus``: each is run
once, and its capture judged by the full grader and by the sealed key); verdicts, scores,
mistakes, diagnoses, differing entries and traced steps must agree, with every part the key
can hold in it.  The designed differences: a *checked* part (judged by a reference function
the kit cannot carry), and a part the key leaves out (``kit = "hidden"``, the default for a
number within a tolerance), are needs-review in the kit.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import sympy as sp

from autograder.grading.pipeline import judged
from autograder.judging.key import KeyDamaged, SealedKey
from autograder.judging.kinds import as_compared
from autograder.judging.sealed_truth import KIT_ONLY
from autograder.report.render import self_check_report
from conftest import (EVERY_HAND_IN, FIXTURES, SAMPLES, TESTS, install_kit, kit_run,
                      reference_table, run_once, sealed_graders, sealed_table, site_packages,
                      summary)


@pytest.fixture(scope="module")
def graders() -> dict[str, tuple]:
    """Per assignment: the assignment, the full grader's answers and a sealed key."""
    return sealed_graders()


def test_a_number_within_a_tolerance_is_left_out_of_the_key_by_default():
    """Week 4 as bundled: its numbers within 1% or 5% are hidden, so the key holds no hash of
    them (their band's cells could be searched for), and the kit says such an answer is
    judged at hand-in, even when it is right."""
    from autograder.authoring.assignment import load_assignment
    from autograder.authoring.catalogue import load_catalogue
    from autograder.authoring.keybuilder import build_key

    assignment = load_assignment(SAMPLES.parent.parent / "week4" / "assignment.toml")
    expected = load_catalogue(assignment)
    document = build_key(assignment, expected)
    hidden = {f"{q.id}/{p.name}" for q in assignment.questions for p in q.parts
              if p.kit == "hidden"}
    assert {"Q1.1/fint", "Q1.1/fxmax", "Q2.1/mu", "Q2.2/frames"} <= hidden
    assert all("value" not in document["parts"][name] for name in hidden)
    question = assignment.question("Q1.1")
    verdict = sealed_table(assignment, SealedKey(document, assignment)).verdict(
        0, expected.answer("Q1.1", "fint"), question, question.part("fint"))
    assert verdict.status == "needs-review" and verdict.notes == (KIT_ONLY,)


def test_the_kit_decides_as_the_full_grader_on_every_fixture_and_sample(corpus):
    """Each hand-in was run once and its capture judged by the full grader and by the key:
    the same verdicts, points, mistakes, diagnoses, differing entries and traced steps, but
    for the kit's one designed difference, a checked part (judged by a reference function
    the kit cannot carry), which it sends to be judged at hand-in."""
    assert len(corpus) > 50
    disagreements = {}
    for name, (_, assignment, full_report, kit_report) in corpus.items():
        full, kit = summary(full_report), summary(kit_report)
        for question in assignment.questions:
            if any(p.kind == "checked" for p in question.parts):
                pairs = zip(kit[question.id][3], full[question.id][3])
                if not all(part[0] == "needs-review" and KIT_ONLY in part[4] or part == whole
                           for part, whole in pairs if part[0] != "missing"):
                    disagreements[(name, question.id)] = ("a checked part judged", kit)
            elif kit[question.id] != full[question.id]:
                disagreements[(name, question.id)] = (full[question.id], kit[question.id])
    assert disagreements == {}


# --------------------------------------------------------------------------- single values

def _values(name: str, graders) -> list[tuple]:
    """Wrong and right answers made from the reference's own, with what each should be."""
    assignment, expected, _ = graders[name]
    cases = []
    for q in assignment.questions:
        for part in q.parts:
            answer = expected.answer(q.id, part.name)
            if not part.answer_kind.symbolic or not isinstance(answer, sp.MatrixBase):
                continue
            cases += [(q, part, answer.applyfunc(sp.expand)),
                      (q, part, -answer), (q, part, 3 * answer), (q, part, answer / 2),
                      (q, part, answer.T), (q, part, answer.applyfunc(lambda e: e * 1.0)),
                      (q, part, answer.subs(sp.Symbol("ka"), sp.Symbol("kq")))]
            off = answer.as_mutable()
            off[0] = off[0] + 1
            cases.append((q, part, off))
    return cases


@pytest.mark.parametrize("name", ["week3", "week5"])
def test_the_kit_names_the_same_mistake_for_the_reference_answer_changed(name, graders):
    """Expanded, negated, scaled (by 3 and by 1/2), transposed, floats, a symbol swapped
    and one entry off, on every matrix answer: the kit's verdict is the full grader's."""
    assignment, expected, key = graders[name]
    full, kit = reference_table(assignment, expected), sealed_table(assignment, key)
    for n, (q, part, value) in enumerate(_values(name, graders)):
        want, got = full.verdict(n, value, q, part), kit.verdict(n, value, q, part)
        assert (got.status, got.mistakes, got.details, got.credit) == \
            (want.status, want.mistakes, want.details, want.credit), (q.id, part.name, value)
        assert got.revealing == ()  # a scale factor is never known to the kit


@pytest.mark.parametrize("given,verdict", [(60, "correct"), (59.41, "correct"),
                                           (60.59, "correct"), (59.39, "incorrect"),
                                           (60.61, "incorrect"), (-60, "incorrect"),
                                           (6, "incorrect"), (0, "incorrect")])
def test_a_number_is_judged_within_its_tolerance(given, verdict, graders):
    """Week 4's internal force, within 1% (scaled to 60 here): the grid of cells finds the
    edges of the band."""
    assignment, expected, key = graders["week4"]
    question = next(q for q in assignment.questions
                    if any(p.kind == "number" for p in q.parts))
    part = next(p for p in question.parts if p.kind == "number")
    answer = expected.answer(question.id, part.name)
    value = sp.Float(given) if isinstance(given, float) else sp.Integer(given)
    value = value * answer / 60  # the bands above are for an answer of 60
    full = reference_table(assignment, expected).verdict(0, value, question, part)
    kit = sealed_table(assignment, key).verdict(0, value, question, part)
    assert (kit.status, kit.mistakes) == (full.status, full.mistakes)
    assert kit.status == verdict


# --------------------------------------------------------------------------- the wheel

@pytest.fixture(scope="module")
def kit_wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("kit")
    done = subprocess.run([sys.executable, "-m", "autograder.cli", "kit", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "pip install graspgrade_kit_week3-" in done.stdout
    (wheel,) = out.glob("*.whl")
    return wheel


def _printed_forms(assignment, expected) -> set[str]:
    """How each answer, step and catalogued mistake of ``assignment`` prints, entry by entry
    (entries that are more than a lone symbol or a short number)."""
    values = []
    for q in assignment.questions:
        for part in q.parts:
            values.append(expected.answer(q.id, part.name))
            values += [e.value for e in expected.catalog(q.id, part.name)]
            for step, count in expected.step_counts(q.id, part.name).items():
                values += [expected.step(q.id, part.name, step, i) for i in range(count)]
    forms = set()
    for value in values:
        if not isinstance(value, sp.Basic) or isinstance(value, sp.logic.boolalg.Boolean):
            continue
        for entry in as_compared(value):
            if entry.is_Atom and (entry.is_Symbol or len(str(entry)) < 4):
                continue
            forms |= {f for f in (str(entry), sp.latex(entry)) if len(f) >= 5}
    return forms


def test_the_kit_holds_no_answer(kit_wheel, graders):
    assignment, expected, _ = graders["week3"]
    with zipfile.ZipFile(kit_wheel) as wheel:
        names = wheel.namelist()
        texts = {n: wheel.read(n).decode("utf-8", "replace") for n in names}
    assert not [n for n in names if n.startswith("reference/")]
    assert not [n for n in names if "/samples/" in n or "/handout/" in n]
    for module in ("expected", "seal", "kit", "listings", "handout", "demo", "gradescope"):
        assert f"autograder/{module}.py" not in names
    assert "assignment/week3/key.json" in names
    forms = _printed_forms(assignment, expected)
    assert len(forms) > 50
    listing = subprocess.run([sys.executable, "-m", "autograder.cli", "reference", "--format",
                              "json"],
                             capture_output=True, text=True, timeout=300).stdout
    assert [f for f in forms if f in listing]  # the forms are how answers really print
    leaks = {(n, f) for n, text in texts.items() for f in forms if f in text}
    assert not leaks


# --------------------------------------------------------------------------- installed alone

@pytest.fixture(scope="module")
def installed_kit(kit_wheel, tmp_path_factory) -> Path:
    """A fresh venv with the kit installed from its wheel and nothing of graspgrade's own."""
    return install_kit(kit_wheel, tmp_path_factory.mktemp("kitvenv") / "venv")


def test_the_installed_kit_has_no_reference_and_only_check(installed_kit):
    python = str(installed_kit / "python")
    for module in ("reference", "autograder.authoring.catalogue",
                   "autograder.authoring.keybuilder"):
        done = subprocess.run([python, "-c", f"import {module}"], capture_output=True,
                              text=True, cwd=installed_kit.parent)
        assert "ModuleNotFoundError" in done.stderr, module
    helped = kit_run(installed_kit, "--help")
    assert helped.returncode == 0 and "check" in helped.stdout
    for command in ("reference", "grade", "handout", "demo", "kit"):
        refused = kit_run(installed_kit, command)
        assert refused.returncode != 0 and "No such command" in refused.stderr, command


@pytest.mark.parametrize("hand_in,fmt", [("course/jq2_sign_slip", "json"),
                                         ("course/pasted_notebook", "json"),
                                         ("course/jq2_sign_slip", "text")])
def test_the_installed_kit_checks_as_graspgrade_check(installed_kit, revealed, hand_in, fmt):
    """The same report, text or JSON (the JSON is what scripts compare), as graspgrade check
    prints of the full grader's report (the corpus's)."""
    kit = kit_run(installed_kit, "check", str(FIXTURES / hand_in), "--format", fmt)
    full = self_check_report(revealed(Path(hand_in).name), fmt)
    assert kit.returncode == 0, kit.stderr
    if fmt == "json":
        assert json.loads(kit.stdout) == json.loads(full)
        assert "\"expected\":" not in kit.stdout  # no such key, anywhere
    else:
        assert kit.stdout == full


CHECK_EACH = TESTS / "check_each.py"


def test_the_installed_kit_checks_every_fixture_as_graspgrade_check(installed_kit, corpus,
                                                                    tmp_path):
    """check --format json in the installed kit, on week-3 fixtures and samples (in one
    process, with the corpus's short time limits in a copy of the kit's own toml), is the
    full graspgrade's check of the same hand-in.  The kit's verdicts are held to the full
    grader's on every hand-in above, in this tree; here the installed copy is held to
    that, on the first hand-in of each fixture folder and of the samples and on every
    notebook (every one with GRASPGRADE_TEST_EVERY_HAND_IN=1)."""
    python = installed_kit / "python"
    toml = site_packages(python) / "assignment" / "week3" / "assignment.toml"
    short = tmp_path / "assignment.toml"
    short.write_text(toml.read_text(encoding="utf-8").replace(
        "time_limit = 60 ", "time_limit = 4 ").replace(
        "notebook_time_limit = 300", "notebook_time_limit = 60"), encoding="utf-8")
    week3 = {str(path): name for name, (path, assignment, _, _) in corpus.items()
             if assignment.id == "week3" and (EVERY_HAND_IN or path.suffix == ".ipynb"
                                              or path == min(path.parent.iterdir()))}
    jobs = tmp_path / "jobs.json"
    jobs.write_text(json.dumps(sorted(week3)), encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    done = subprocess.run([str(python), str(CHECK_EACH), str(short), str(jobs)],
                          capture_output=True, text=True, timeout=900, env=env,
                          cwd=installed_kit.parent)
    assert done.returncode == 0, done.stderr[-3000:]
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(lines) == len(week3) >= 10
    differ = {}
    for line in lines:
        full = json.loads(self_check_report(corpus[week3[line["job"]]][2], "json"))
        if line["report"] != full:
            differ[week3[line["job"]]] = _difference(line["report"], full)
    assert not differ


def _difference(got, want, where=""):
    """Where two JSON documents first differ, and how."""
    if isinstance(want, dict) and isinstance(got, dict) and got.keys() == want.keys():
        return next((_difference(got[k], want[k], f"{where}.{k}") for k in want
                     if got[k] != want[k]), None)
    if isinstance(want, list) and isinstance(got, list) and len(got) == len(want):
        return next((_difference(g, w, f"{where}[{i}]") for i, (g, w)
                     in enumerate(zip(got, want)) if g != w), None)
    return where, got, want


def test_the_kit_decides_alike_on_the_forced_portable_path(corpus, graders, monkeypatch):
    """The parity test again on the portable path (forced), for a script and a folder that
    fail midway and two notebooks, one failing at a cell: the same capture, so the same kit
    report as on the confined path.  (tests/sandbox/test_portable.py shows the portable
    path capturing every way a run fails and every notebook as the confined one does.)"""
    from autograder.sandbox import platform as capabilities

    monkeypatch.setenv(capabilities.FORCE_VARIABLE, "1")
    capabilities.this_platform.cache_clear()
    try:
        for name in ("week3/raises_after_q1.py", "week3/good_and_bad", "week3/q2_raises.ipynb",
                     "week3/sections_reuse_names.ipynb"):
            path, assignment, _, kit_report = corpus[name]
            _, _, key = graders[assignment.id]
            portable = judged(run_once(path, assignment), assignment,
                              sealed_table(assignment, key))
            assert summary(portable) == summary(kit_report), name
    finally:
        capabilities.this_platform.cache_clear()


WITHOUT_LINUX = TESTS / "without_linux.py"


@pytest.mark.parametrize("hand_in", ["course/jq2_sign_slip", "notebooks/q2_raises.ipynb"])
def test_the_installed_kit_checks_alike_on_the_portable_path(installed_kit, revealed, hand_in,
                                                             tmp_path):
    """The kit as a student on Windows or macOS runs it: forced onto the portable path, its
    sandbox without Linux's pieces (resource, fork, alarms, UNIX sockets...), it reports as
    graspgrade check does on the confined path, and says in one line what the code ran
    without."""
    python = installed_kit / "python"
    wrapper = tmp_path / "python"
    wrapper.write_text(f"#!/bin/sh\nexec {shlex.quote(str(python))} -I -S "
                       f"{shlex.quote(str(WITHOUT_LINUX))} \"$@\"\n", encoding="utf-8")
    wrapper.chmod(0o755)
    env = {**{k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")},
           "GRASPGRADE_PORTABLE": "1", "WITHOUT_LINUX_PYTHON": str(wrapper)}
    path = str(FIXTURES / hand_in)
    kit = subprocess.run([str(python), str(WITHOUT_LINUX), "-m", "autograder.cli", "check",
                          path, "--format", "json"], capture_output=True, text=True,
                         timeout=300, env=env, cwd=installed_kit.parent)
    full = self_check_report(revealed(Path(hand_in).name), "json")
    assert kit.returncode == 0, kit.stderr
    assert json.loads(kit.stdout) == json.loads(full)
    assert "note: your code ran without: a memory limit (this platform has none)" in kit.stderr
    assert "It is your own code on your own machine" in kit.stderr


def test_a_damaged_key_is_said_so_not_a_traceback(installed_kit):
    python = str(installed_kit / "python")
    found = subprocess.run([python, "-c", "from assignment import sealed_key; "
                            "print(sealed_key())"], capture_output=True, text=True,
                           cwd=installed_kit.parent, check=True).stdout.strip()
    key = Path(found)
    kept = key.read_bytes()
    try:
        for damage in (b"{not json", b'{"format": 99}', kept.replace(b'"Q1/', b'"Q9/')):
            key.write_bytes(damage)
            done = kit_run(installed_kit, "check", str(FIXTURES / "broken/syntax_error.py"))
            assert done.returncode == 1
            assert "sealed key key.json cannot be used" in done.stderr
            assert "install the kit again" in done.stderr and "Traceback" not in done.stderr
    finally:
        key.write_bytes(kept)


def test_a_key_of_another_assignment_is_refused(graders, tmp_path):
    week3, _, _ = graders["week3"]
    _, _, week5_key = graders["week5"]
    path = tmp_path / "key.json"
    path.write_text(json.dumps(week5_key.document), encoding="utf-8")
    with pytest.raises(KeyDamaged, match="not the key of 'week3'"):
        SealedKey.load(path, week3)
