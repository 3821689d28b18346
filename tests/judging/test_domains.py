"""Symbol domains ([symbols] in assignment.toml): the judge's points lie inside them, its
proofs use them, and a value right on the domain is right (autograder/judging/compare.py)."""

import pytest
import sympy as sp

from autograder.authoring.assignment import AssignmentError, SymbolDomain, load_assignment
from autograder.judging.compare import Domain, _random_points, compare, domains_of, on_domains

u, rho = sp.symbols("u rho")
CHART = {"u": Domain(-sp.pi / 2, sp.pi / 2), "rho": Domain(positive=True)}


def test_every_point_lies_strictly_inside_the_domain():
    points = _random_points({u, rho}, 0, CHART) + _random_points({u, rho}, 12345, CHART)
    for point in points:
        assert -sp.pi / 2 < point[u] < sp.pi / 2 and point[u].is_Rational
        assert point[rho] > 0
    half_open = Domain(low=sp.Integer(2))
    assert all(half_open.place(sp.Rational(k, 2)) > 2 for k in range(1, 21))


def test_a_value_right_on_the_domain_is_proved_right_and_one_off_it_is_not():
    on_chart = sp.ImmutableMatrix([[rho * sp.Abs(sp.cos(u))]])
    want = sp.ImmutableMatrix([[rho * sp.cos(u)]])
    assert compare(on_chart, want, domains=CHART).equal is True
    assert compare(on_chart, want).equal is False  # without the domain, u = 5 is a point
    assert on_domains(sp.Abs(sp.cos(u)) - sp.cos(u), CHART) == 0
    assert on_domains(sp.sqrt(rho**2), CHART) == sp.Symbol("rho", positive=True)


def test_domains_are_declared_strictly(tmp_path):
    assert domains_of({"u": SymbolDomain("-pi/2", "pi/2")})["u"].high == sp.pi / 2
    base = ('[[question]]\nid = "Q1"\ntitle = "t"\npoints = 1\nkind = "expression"\n'
            'reference = "answers.py:f"\nnames = ["a"]\n')
    (tmp_path / "answers.py").write_text("def f():\n    return 1\n", encoding="utf-8")
    for table, words in (('u = { min = "pi/2", max = "-pi/2" }', "min must be less than max"),
                         ('u = { min = "__import__(\'os\')" }', "must be a number"),
                         ('u = { low = 1 }', "unknown key 'low'"),
                         ('u = { positive = "yes" }', "positive must be true or false")):
        (tmp_path / "assignment.toml").write_text(f"[symbols]\n{table}\n\n{base}",
                                                  encoding="utf-8")
        with pytest.raises(AssignmentError, match=words):
            load_assignment(tmp_path / "assignment.toml")
