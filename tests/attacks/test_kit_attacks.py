"""Attacks on the student kit and its sealed key (authoring/keybuilder.py, judging/key.py,
judging/sealed_truth.py, authoring/kit.py).

Attacks on three fronts: reading answers out of what the wheel ships, hand-ins on which the
kit's verdict differs from the full grader's, and hostile or damaged inputs.  Most compare
one value judged by both tables (``Judgements.verdict``: the same call binding and scoring
make), so no sandbox run is needed; the robustness test runs one hand-in once and judges
its capture both ways.

Failing tests are defects.  :func:`by_design` (a strict xfail that only an assertion may
fail) marks what docs/threat-model.md documents as the key's threat model or its precision:
they pass while that stays true.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import time
from decimal import ROUND_HALF_EVEN, Decimal, localcontext
from fractions import Fraction

import pytest
import sympy as sp
from conftest import reference_table, run_once, sealed_graders, sealed_table

from autograder.grading.pipeline import judged
from autograder.judging.hashing import Seal
from autograder.judging.key import KeyDamaged, SealedKey

ka, kb, kc, kq, w, link, fn, r = sp.symbols("ka kb kc kq w link fn r")
rho, u = sp.symbols("rho u")


def _q1(ka=ka, kb=kb, kc=kc, w=w, link=link) -> sp.Matrix:
    """Week 3's Q1 as `graspgrade reference` prints it."""
    m = sp.zeros(6)
    m[0, 0] = 2 * (kb + kc) / link**2
    m[0, 5] = m[5, 0] = -2 * kc * w / link**2
    m[1, 1] = 2 * kc / link**2
    m[2, 2] = 2 * ka / link**2
    m[4, 4] = 2 * ka * w**2 / link**2
    m[5, 5] = 2 * kc * w**2 / link**2
    return m


def by_design(reason: str):
    """A limit the threat model documents: the test fails on its assertion while it holds."""
    return pytest.mark.xfail(strict=True, raises=AssertionError,
                             reason=f"by design (docs/threat-model.md): {reason}")


def _graders(name: str):
    """The assignment, its answers, its key's document and the key (built once per run)."""
    assignment, expected, key = sealed_graders()[name]
    return assignment, expected, key.document, key


@pytest.fixture(scope="module")
def week3():
    return _graders("week3")


@pytest.fixture(scope="module")
def week4():
    return _graders("week4")


@pytest.fixture(scope="module")
def week5():
    return _graders("week5")


def _part(assignment, qid: str, name: str | None = None):
    question = next(q for q in assignment.questions if q.id == qid)
    return question, (question.parts[0] if name is None else
                      next(p for p in question.parts if p.name == name))


def _both(graders, qid: str, value, part: str | None = None, budget_s: float | None = None):
    """The full grader's and the kit's verdict on one value of one question."""
    assignment, expected, _, key = graders
    question, p = _part(assignment, qid, part)
    full, kit = reference_table(assignment, expected), sealed_table(assignment, key)
    if budget_s is not None:
        full.budget_s = kit.budget_s = budget_s
    return full.verdict(0, value, question, p), kit.verdict(0, value, question, p)


def _told(verdict) -> tuple:
    """What the student is told, but the wording: status, credit, mistakes."""
    return verdict.status, verdict.credit, verdict.mistakes


# --------------------------------------------------------------------------- 1. answers

def _printed_forms(value, number: bool = False) -> set[str]:
    """How an answer (or its entries) would appear if it were stored in clear; for a number,
    also as a decimal."""
    values = list(value) if isinstance(value, sp.MatrixBase) else [value]
    found = set()
    for v in values:
        v = sp.sympify(v)
        if v.is_Atom and (v.is_Symbol or (v.is_number and abs(v) <= 1)):
            continue  # trivially guessable: 0, ±1, a bare symbol
        for show in (str, sp.latex, sp.srepr, lambda e: str(sp.expand(e)),
                     lambda e: str(sp.factor(e))):
            found.add(show(v))
        if number:
            found |= {str(sp.N(v, 6)), repr(float(v))}
    if isinstance(value, sp.MatrixBase):
        found |= {str(value), sp.latex(value)}
    return {f for f in found if len(f) >= 4}


@pytest.mark.parametrize("name", ["week3", "week4", "week5"])
def test_the_wheel_holds_no_printed_form_of_an_answer(name, week3, week4, week5):
    """Every file the kit ships, the key included, is free of every answer's printed
    forms (str, latex, srepr, expanded, factored; the number as written)."""
    from autograder.authoring.kit import kit_files

    assignment, expected, doc, _ = {"week3": week3, "week4": week4, "week5": week5}[name]
    files = {path: data.decode("utf-8", "replace")
             for path, data in kit_files(assignment, doc).items()}
    leaks = []
    for q in assignment.questions:
        for p in q.parts:
            if p.answer_kind.textual:
                continue  # a person's to judge: the kit holds no answer of it, nor a rubric
            value = expected.answer(q.id, p.name)
            if isinstance(value, (list, tuple)):
                value = sp.Matrix(value)
            forms = _printed_forms(value, number=p.kind == "number")
            leaks += [(q.id, p.name, form, path) for form in forms
                      for path, text in files.items() if form in text]
    assert not leaks


def _digest(salt: str, *parts: object) -> str:
    text = "\x1f".join(str(p) for p in (salt, *parts))
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:24]


def _canonical(q: Fraction) -> str:
    """sealed.canonical of a rational, in plain Python (what an attacker would write)."""
    with localcontext() as ctx:
        ctx.prec = 60
        d = Decimal(q.numerator) / Decimal(q.denominator)
        if abs(d) < Decimal("1e-40"):
            return "0"
        ctx.prec, ctx.rounding = 30, ROUND_HALF_EVEN
        return format((+d).normalize(), "e")


def _recover(doc: dict, context: str, max_degree: int = 1) -> dict[int, str]:
    """Entries of a sealed answer found by trying c * a monomial of its own symbols (c a
    small rational, exponents -1..1) against key.json alone."""
    salt = doc["salt"]
    variant = doc["parts"][context]["answer"]["variants"][""]
    symbols = variant["symbols"]
    seal = Seal(salt)
    points = [{s: Fraction(int(seal.value_of(s, k).p), int(seal.value_of(s, k).q))
               for s in symbols} for k in range(3)]
    found = {}
    for powers in itertools.product(range(-max_degree, max_degree + 1), repeat=len(symbols)):
        values = [Fraction(1)] * 3
        for k in range(3):
            for s, e in zip(symbols, powers):
                values[k] *= points[k][s] ** e
        for c in (Fraction(a, b) * g for a in (1, 2, 3, 4) for b in (1, 2) for g in (1, -1)):
            text = "|".join(_canonical(c * v) for v in values)
            for i, h in enumerate(variant["entries"]):
                if i not in found and _digest(salt, "entry", context, i, text) == h:
                    found[i] = f"{c}*" + "*".join(f"{s}**{e}" for s, e in zip(symbols, powers))
    return found


@by_design("the key confirms candidates offline, so a search of small expressions reads "
           "answers out of key.json alone in well under a second")
def test_key_json_alone_does_not_give_answers_to_a_small_search(week3, week4):
    """Offline, with key.json and a few lines of stdlib: Q5's whole table and min_fingers,
    Q4r (= w), Q3's two monomial entries, and week 4's largest X force in Part 2 (2)."""
    _, _, doc, _ = week3
    salt, started, recovered = doc["salt"], time.monotonic(), {}
    cells = doc["parts"]["Q5/table"]["value"]["cell"]
    recovered["Q5/table"] = [[next((n for n in range(-100, 101) if _digest(
        salt, "cell", "Q5/table", i, j, n) == h), None) for j, h in enumerate(row)]
        for i, row in enumerate(cells)]
    recovered["Q5/min_fingers"] = next((n for n in range(-100, 101) if _digest(
        salt, "integer", "Q5/min_fingers", n) == doc["parts"]["Q5/min_fingers"]["value"]
        ["exact"]), None)
    recovered["Q4r"] = _recover(doc, "Q4r/answer")
    recovered["Q3"] = _recover(doc, "Q3/answer")
    _, _, doc4, _ = week4
    number = doc4["parts"]["Q1.2/fxmax"]["value"]
    recovered["week4 Q1.2"] = next((n for n in range(0, 10**4) if _digest(
        doc4["salt"], "number", "Q1.2/fxmax", _canonical(Fraction(n))) == number["exact"]),
        None)
    elapsed = time.monotonic() - started
    assert recovered["Q5/table"][0][0] is None and recovered["Q5/min_fingers"] is None and \
        not recovered["Q4r"] and len(recovered["Q3"]) < 2 and recovered["week4 Q1.2"] is None, \
        f"recovered in {elapsed:.2f} s: {recovered}"


@by_design("the three points follow from the public salt, so a value built to agree there "
           "fools the kit")
def test_a_value_forged_at_the_three_points_is_not_accepted(week3):
    """r_crit = w + (w - p0)(w - p1)(w - p2) with p_k the salt's points for w."""
    _, _, doc, _ = week3
    seal = Seal(doc["salt"])
    forged = w + sp.Mul(*[(w - seal.value_of("w", k)) for k in range(3)])
    full, kit = _both(week3, "Q4r", forged)
    assert full.status == "incorrect"
    assert kit.status == full.status


# --------------------------------------------------------------------------- 2. parity

@pytest.mark.parametrize("value", [
    pytest.param(-_q1() * (1 + 5e-12), id="negated-and-off-by-5e-12"),
    pytest.param(_q1() * (1 + 3e-12), id="times-1.000000000003"),
    pytest.param(_q1() * sp.Rational(1, 10**45), id="times-1e-45-exact"),
])
def test_a_scaled_answer_gets_the_scaled_partial_credit_in_the_kit(value, week3):
    """The full grader finds the factor (a float factor within its float tolerance, or any
    exact one) and gives Q1 its scaled partial credit (0.25, 5 points); the kit's
    normalised hashes are exact to 30 digits, so a float factor's rounding (or entries
    below the kit's absolute 1e-40 'zero') loses the diagnosis and the points."""
    full, kit = _both(week3, "Q1", value)
    assert full.mistakes == ("scaled",) and full.credit == 0.25
    assert _told(kit) == _told(full)


@pytest.mark.parametrize("value", [
    pytest.param(_q1() + sp.Matrix(6, 6, lambda i, j: sp.Rational(1, 10**41)
                                                 if (i, j) == (1, 0) else 0),
                 id="a-zero-entry-is-1e-41"),
    pytest.param(_q1() + sp.Matrix(6, 6, lambda i, j: sp.Rational(1, 10**35)
                                   if (i, j) == (0, 0) else 0),
                 id="an-entry-off-by-1e-35",
                 marks=by_design("values are hashed at 30 significant digits")),
])
def test_an_exactly_wrong_answer_is_not_correct_in_the_kit(value, week3):
    """Exact rationals that differ from the answer below the 30 hashed digits (or below
    1e-40 where the answer is 0): the full grader compares exactly and says incorrect; the
    kit says correct, full marks."""
    full, kit = _both(week3, "Q1", value)
    assert full.status == "incorrect"
    assert kit.status == full.status


def _with(entry, value):
    m = _q1()
    m[entry] = value
    return m


@pytest.mark.parametrize("qid,value", [
    pytest.param("Q1", _with((3, 3), sp.nan), id="Q1-nan-entry"),
    pytest.param("Q1", _with((0, 0), sp.zoo), id="Q1-zoo-entry"),
    pytest.param("Q1", _with((0, 0), 2 * (kb + kc) / link**2 + sp.zoo), id="Q1-pole-entry"),
    pytest.param("Q1", _q1() * sp.oo, id="Q1-times-oo"),
    pytest.param("Q4r", sp.nan, id="Q4r-nan"),
    pytest.param("Q4r", sp.oo, id="Q4r-oo"),
])
def test_undefined_entries_get_the_full_graders_verdict(qid, value, week3):
    """nan, zoo and oo: the full grader cannot decide and sends the question to a person
    (needs-review); the kit says incorrect, and for nan/zoo adds the [numeric-values]
    mistake ("numbers where the assignment keeps symbols", "missing symbols: kb")."""
    full, kit = _both(week3, qid, value)
    assert full.status == "needs-review"
    assert _told(kit) == _told(full)


@by_design("the kit evaluates a value at all three points before it can compare, so a value "
           "that is costly to evaluate spends the question's budget and goes to a person")
def test_a_power_tower_is_judged_as_the_full_grader_judges_it(week3):
    """Week 3's Q4r = w**w**w**w: the full grader says incorrect at once; the kit evaluates
    the tower at its points to 50 digits, spends the question's whole budget and says
    needs-review."""
    w = sp.Symbol("w", positive=True)
    started = time.monotonic()
    full, kit = _both(week3, "Q4r", w**w**w**w, budget_s=3)
    assert full.status == "incorrect"
    assert kit.status == full.status, (kit.notes, f"{time.monotonic() - started:.1f} s")


def _edges(value, tolerance: float) -> list:
    """Numbers at and around the two edges of a relative tolerance's band about ``value``:
    the edge exactly, a float either side of it, and a part in a million either side."""
    found = []
    band = sp.Rational(str(tolerance))
    for edge in (value * (1 - band), value * (1 + band)):
        exact = float(sp.N(edge, 30))
        found += [sp.nsimplify(edge), sp.Float(exact), sp.Float(math.nextafter(exact, 0)),
                  sp.Float(math.nextafter(exact, math.inf)), edge * (1 - sp.Rational(1, 10**6)),
                  edge * (1 + sp.Rational(1, 10**6))]
    return found


@pytest.mark.parametrize("qid,part", [("Q1.1", "fint"), ("Q1.2", "fxmax"), ("Q2.1", "mu")])
def test_a_number_on_the_edge_of_its_tolerance_gets_the_full_graders_verdict(qid, part, week4):
    """Week 4's numbers (within 1% or 5%): at the very edges of the band, the edge itself and
    a float either side, the kit and the full grader decide by the same grid cells."""
    assignment, expected, _, _ = week4
    _, p = _part(assignment, qid, part)
    values = _edges(expected.answer(qid, part), p.options["tolerance"])
    told = [(_told(full), _told(kit)) for full, kit in
            (_both(week4, qid, v, part) for v in values)]
    assert [f for f, _ in told] == [k for _, k in told]
    assert {f[0] for f, _ in told} == {"correct", "incorrect"}  # the edges were crossed


def test_a_swept_number_on_the_edge_of_a_mistake_is_named_alike(week4):
    """1.0100000000000002, a sweep's 1.01, lies a float beyond 1% of the value Part 1's
    largest X force takes with both mistakes made (1): the two graders name it alike."""
    full, kit = _both(week4, "Q1.1", sp.Float(1.0100000000000002), "fxmax")
    assert _told(kit) == _told(full)


@pytest.mark.parametrize("qid,value", [
    ("Q1", _q1().applyfunc(sp.expand)), ("Q1", _q1().applyfunc(sp.factor)),
    ("Q1", _q1(link=1)), ("Q1", _q1() * 1.0), ("Q1", _q1(link=sp.Float(1))),
    ("Q1", _q1(*sp.symbols("k1 k2 k3 W L"))), ("Q1", -_q1()), ("Q1", 3 * _q1()),
    ("Q1", _q1() / 2), ("Q1", _q1() * link), ("Q1", _q1(ka=kq)), ("Q1", _q1(kb=kc, kc=kb)),
    ("Q1", _q1(ka=2, kb=3, kc=5)), ("Q1", _q1() * sp.I), ("Q1", _q1() * 10**300),
    ("Q4r", w), ("Q4r", 1.0 * w), ("Q4r", -w), ("Q4r", 2 * w), ("Q4r", r), ("Q4r", 0),
    ("Q4r", sp.Eq(r, w)), ("Q4r", sp.Symbol("half_width")), ("Q4r", w * sp.I),
])
def test_the_kit_agrees_on_common_forms_and_mistakes(qid, value, week3):
    """Forms and classic mistakes where the two agree today (kept as a guard)."""
    full, kit = _both(week3, qid, value)
    assert (_told(kit), kit.details) == (_told(full), full.details)


# --------------------------------------------------------------------------- 3. robustness

HOSTILE = '''
import sympy as sp
w, link, ka, kb, kc, kq, fn = sp.symbols("w link ka kb kc kq fn")
Kbtotal = sp.MatrixSymbol("Kb", 6, 6)
K = sp.zeros(6)
K[0, 0] = sp.Symbol("k\\u0430") / sp.Symbol("\\ud800") + sp.Symbol("ka\\x1f0")
K[1, 1] = sp.Symbol("sealed") * sp.Symbol("ka", commutative=False)
K[2, 2] = sp.Function("f")(w) + sp.Integral(sp.sin(1 / w), (w, 0, 1))
K[3, 3] = 10 ** (10 ** 5)
Kbtotal_soft = K
e = w
for _ in range(300):
    e = sp.sin(e)
Kjtotal = sp.diag(e, sp.nan, sp.zoo, sp.oo, -sp.oo, w ** (10 ** 12))
Kjtotal_rolling = sp.ones(5, 6) * w
r_crit = "r = w = \\u00b2"
c_table = [[1, 2], [3]]
min_fingers = 10 ** 5000
'''


def test_hostile_values_never_crash_the_kit(week3, tmp_path):
    """Non-ASCII, surrogate and separator-laden symbol names, the placeholder's own name,
    non-commutative symbols, undefined functions, integrals, huge integers, nan/zoo/oo,
    wrong shapes, ragged tables: the kit judges every question without an exception."""
    assignment, expected, _, key = week3
    path = tmp_path / "hostile.py"
    path.write_text(HOSTILE, encoding="utf-8")
    captured = run_once(path, assignment)
    table = sealed_table(assignment, key)
    table.budget_s = 3
    report = judged(captured, assignment, table)
    assert {q.question.id for q in report.questions} == {q.id for q in assignment.questions}
    assert all(q.verdict in ("correct", "incorrect", "partial", "needs-review", "error",
                             "missing") for q in report.questions)


def test_a_key_that_is_json_but_no_object_is_damaged(week3, tmp_path):
    """key.json = [] : a KeyDamaged (the kit's one-line message), not an AttributeError
    (which check reports as 'internal error ... a bug in graspgrade')."""
    assignment = week3[0]
    path = tmp_path / "key.json"
    path.write_text("[]", encoding="utf-8")
    with pytest.raises(KeyDamaged):
        SealedKey.load(path, assignment)


def test_a_key_with_truncated_hashes_is_damaged_when_loaded(week3, tmp_path):
    """A key whose parts are all there but whose Q1 has 3 of its 36 entry hashes loads
    without complaint and then fails mid-judging with an IndexError ('internal error' in
    check); it should be refused as damaged when it is loaded."""
    assignment, expected, doc, _ = week3
    broken = json.loads(json.dumps(doc))
    variant = broken["parts"]["Q1/answer"]["answer"]["variants"][""]
    variant["entries"] = variant["entries"][:3]
    path = tmp_path / "key.json"
    path.write_text(json.dumps(broken), encoding="utf-8")
    try:
        key = SealedKey.load(path, assignment)
    except KeyDamaged:
        return
    question, part = _part(assignment, "Q1")
    try:
        found = sealed_table(assignment, key).verdict(0, _q1(), question, part)
    except Exception as exc:  # what check turns into "internal error (...)"
        found = repr(exc)
    pytest.fail(f"a truncated key was loaded and judged with: {found}")


def test_the_kit_does_not_suggest_the_commands_it_hides(week3, tmp_path, monkeypatch):
    """In the kit, `graspgrade reference` says "No such command 'reference'. Did you mean
    'reference'?": click's suggestion reads the hidden commands, so the kit names the TA's
    and instructor's commands, and suggests the very command it refuses."""
    from click.testing import CliRunner

    import assignment as data
    from autograder.cli.main import main

    key = tmp_path / "key.json"
    key.write_text(json.dumps(week3[2]), encoding="utf-8")
    monkeypatch.setattr(data, "sealed_key", lambda: key)
    for command in ("reference", "grade", "handout"):
        result = CliRunner().invoke(main, [command])
        assert result.exit_code != 0
        assert "Did you mean" not in result.output, result.output


def test_the_kit_carries_no_rubric_of_a_written_answer(week5):
    """A rubric says what a right written answer holds: it is for course staff only."""
    from autograder.authoring.kit import kit_files

    assignment, _, doc, _ = week5
    toml = kit_files(assignment, doc)["assignment/week5/assignment.toml"].decode("utf-8")
    rubrics = [p.options["rubric"] for q in assignment.questions for p in q.parts
               if p.kind == "written"]
    assert rubrics and not any(r in toml for r in rubrics) and "rubric" not in toml


def test_a_rubric_the_kit_cannot_leave_out_stops_the_build_with_a_sentence():
    from autograder.authoring.assignment import AssignmentError
    from autograder.authoring.kit import without_rubrics

    with pytest.raises(AssignmentError, match="not on a line of its own"):
        without_rubrics('[[question]]\nid = "Q1"\nrubric = """the answer\nis 42"""\n')
    assert without_rubrics('a = 1\n  rubric = "say \\"x\\"" # why\nb = 2\n') == "a = 1\nb = 2\n"
