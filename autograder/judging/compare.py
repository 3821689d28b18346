"""Equivalence of symbolic values, as the full grader decides it against the reference.

Two matrices of one shape are compared entry by entry.  Both sides are evaluated exactly at
random rational points first: a nonzero difference there proves the entries differ.  Entries
that agree at every point are then proved equal by ``cancel`` (rational functions) or
``simplify`` under a time budget; what neither proves nor refutes is *undecided*.

A student's symbols may be *read* through the assignment's aliases (paper notation: ``r`` for
the half-width), accepted specialisations (``link = 1``) are applied, and floats are
rationalised; each of these is reported when it was needed.  The sealed key
(:mod:`autograder.judging.sealed_truth`) decides the same questions by hash and shares the
readings and the specialisation decision made here.
"""

from __future__ import annotations

import random
import secrets
from collections.abc import Callable
from dataclasses import dataclass
from itertools import product
from typing import Any

import sympy as sp

from autograder.budget import Deadline, OverBudget

POINTS = 3
SIMPLIFY_BUDGET_S = 2.0  # one entry's proof
FLOAT_TOLERANCE = sp.Rational(1, 10**12)
MAX_READINGS = 64


@dataclass(frozen=True)
class Comparison:
    """The outcome of comparing two equally shaped matrices entry by entry."""

    equal: bool | None  # None: undecided
    differing: tuple[tuple[int, int], ...] = ()
    undecided: tuple[tuple[int, int], ...] = ()
    inexact: bool = False  # equal only within the float tolerance


# --------------------------------------------------------------------------- at points

def has_float(expr: sp.Basic) -> bool:
    return any(isinstance(a, sp.Float) for a in sp.preorder_traversal(expr))


def rationalise(value: sp.Basic) -> sp.Basic:
    """Replace each float by the simple rational within relative 1e-12 of it, if any."""
    floats = {a for a in sp.preorder_traversal(value) if isinstance(a, sp.Float)}
    swap = {}
    for f in floats:
        q = sp.Rational(str(f)).limit_denominator(10**9)
        if abs(q - sp.Rational(str(f))) <= FLOAT_TOLERANCE * max(abs(q), 1):
            swap[f] = q
    return value.xreplace(swap) if swap else value


@dataclass(frozen=True)
class Domain:
    """Where a symbol's values lie, as the assignment declares it: an open interval (either
    end may be missing) and whether it is positive."""

    low: sp.Expr | None = None
    high: sp.Expr | None = None
    positive: bool = False

    @classmethod
    def of(cls, declared: Any) -> "Domain":
        """The domain an assignment declares (:class:`autograder.authoring.assignment.
        SymbolDomain`: its bounds as text, checked when the toml was read)."""
        bound = lambda text: None if text is None else sp.sympify(text, rational=True)  # noqa: E731
        return cls(bound(declared.low), bound(declared.high), declared.positive)

    def place(self, value: sp.Rational) -> sp.Rational:
        """A default point's ``value`` (in [0.5, 10]) moved into the interval, keeping its
        place there: a rational strictly inside it, so that no answer is called wrong at a
        point outside the symbol's domain."""
        if self.low is None and self.high is None:
            return value
        low = self.low if self.low is not None else self.high - 10
        high = self.high if self.high is not None else low + 10
        fraction = sp.Rational(1, 20) + sp.Rational(9, 10) * (value - sp.Rational(1, 2)) / \
            sp.Rational(19, 2)
        return sp.Rational(str(sp.N(low + fraction * (high - low), 20))).limit_denominator(
            10**9)

    @property
    def assumed(self) -> dict[str, bool]:
        """The sympy assumptions that hold everywhere in the domain."""
        if self.positive or self.low is not None and self.low >= 0:
            return {"positive": True}
        if self.high is not None and self.high <= 0:
            return {"negative": True}
        return {"real": True} if self.low is not None or self.high is not None else {}


Domains = dict[str, Domain]


def domains_of(declared: dict[str, Any]) -> Domains:
    """The judge's domains of an assignment's declared ones, by symbol name."""
    return {name: Domain.of(d) for name, d in declared.items()}


def _random_points(symbols: set[sp.Symbol], seed: int, domains: Domains | None = None
                   ) -> list[dict]:
    rng = random.Random(seed)
    ordered = sorted(symbols, key=lambda s: s.name)
    domains = domains or {}
    points = []
    for _ in range(POINTS):
        point = {}
        for s in ordered:
            value = sp.Rational(rng.randint(10**6, 10**7), rng.randint(10**6, 2 * 10**6))
            point[s] = domains[s.name].place(value) if s.name in domains else value
        points.append(point)
    return points


def _zero_at_point(value: sp.Expr, scale: sp.Expr | None) -> bool | None:
    """Is an evaluated difference zero?  None when the point cannot tell (a pole, or a
    value too small to call nonzero without a proof).  ``scale`` turns on the float test."""
    if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        return None
    if value.is_Rational:
        return value == 0
    number = sp.N(value, 40)
    if not number.is_number:
        return None
    if scale is not None:
        return bool(abs(number) <= FLOAT_TOLERANCE * scale)
    return False if abs(number) > sp.Float("1e-30") else None


def _scale(want: sp.MatrixBase, point: dict) -> list[sp.Expr]:
    """What each entry's float error is measured against at ``point``: the entry's own size,
    or for an entry that should be 0 the size of the whole matrix (rounding noise)."""
    sizes = [abs(sp.N(e.xreplace(point), 20)) for e in want]
    sizes = [s if s.is_number else sp.Integer(0) for s in sizes]
    whole = max(sizes + [sp.Integer(1)])
    return [s if s != 0 else whole for s in sizes]


SIGN_SAMPLES = 16
"""Points at which an absolute value's argument is evaluated to find its sign on a domain."""


def on_domains(value: sp.Expr, domains: Domains) -> sp.Expr:
    """``value`` as it is on the symbols' domains: each symbol with the assumptions that hold
    there (a positive radius), and each ``Abs`` whose argument keeps one sign at points all
    over the domains (``Abs(cos(u))`` with u in (-pi/2, pi/2)) replaced by that argument, or
    its negation.  (A sign found at points, as the comparison itself finds differences.)"""
    if not domains or not value.free_symbols & {sp.Symbol(n) for n in domains}:
        return value
    samples = [{s: domains[s.name].place(sp.Rational(1, 2) + sp.Rational(19, 2) * (k + 1)
                                         / (SIGN_SAMPLES + 1)) if s.name in domains
                else sp.Rational(k + 1, 2) for s in value.free_symbols}
               for k in range(SIGN_SAMPLES)]
    for absolute in sorted(value.atoms(sp.Abs), key=sp.count_ops):
        inside = absolute.args[0]
        signs = {sp.sign(sp.N(inside.xreplace(point), 30)) for point in samples}
        if signs == {1}:
            value = value.xreplace({absolute: inside})
        elif signs == {-1}:
            value = value.xreplace({absolute: -inside})
    renamed = {sp.Symbol(n): sp.Symbol(n, **d.assumed) for n, d in domains.items() if d.assumed}
    return value.xreplace(renamed)


def _prove_zero(diff: sp.Expr, domains: Domains | None = None) -> bool | None:
    """True if ``diff`` is provably 0 (on the symbols' ``domains``), None if the proof ran
    out of time or tools."""
    deadline = Deadline(SIMPLIFY_BUDGET_S)
    try:
        with deadline:
            diff = on_domains(diff, domains or {})
            if diff.is_rational_function():
                return sp.cancel(diff) == 0
            return True if sp.simplify(diff) == 0 else None
    except OverBudget as error:
        if not deadline.expired(error):
            raise
        return None


def compare(got: sp.MatrixBase, want: sp.MatrixBase, *, seed: int = 0,
            prove: bool = True, domains: Domains | None = None,
            first_difference: bool = False) -> Comparison:
    """Compare two matrices of one shape; ``prove=False`` trusts agreement at the points.

    Entries are evaluated exactly at random rational points; with floats in ``got`` a
    difference within 1e-12 of the expected matrix's size counts as zero, and since such a
    comparison is never proved, it is also made at points drawn afresh each time.  With
    ``first_difference``, the comparison ends at the first entry found to differ (whether
    the two are equal, not where they differ).
    """
    inexact = has_float(got)
    symbols = set(got.free_symbols) | set(want.free_symbols)
    points = _random_points(symbols, seed, domains)
    if inexact:  # never proved, so also at points no hand-in can know in advance
        points += _random_points(symbols, secrets.randbits(64), domains)
    pending = [i for i in range(len(want)) if got[i] != want[i]]
    differing: set[int] = set()
    for point in points:
        scale = _scale(want, point) if inexact else None
        for i in pending:
            size = scale[i] if scale else None
            if _zero_at_point((got[i] - want[i]).xreplace(point), size) is False:
                differing.add(i)
                if first_difference:
                    break
        pending = [i for i in pending if i not in differing]
        if not pending or differing and first_difference:
            break
    undecided = []
    if prove and not inexact and not (differing and first_difference):
        undecided = [i for i in pending if _prove_zero(got[i] - want[i], domains) is not True]
    if differing:
        return Comparison(False, _cells(differing, want.cols), _cells(undecided, want.cols),
                          inexact)
    if undecided:
        return Comparison(None, (), _cells(undecided, want.cols), inexact)
    return Comparison(True, inexact=inexact)


def _cells(indices: set[int] | list[int], cols: int) -> tuple[tuple[int, int], ...]:
    return tuple(divmod(i, cols) for i in sorted(indices))


def matches(got: sp.MatrixBase, want: sp.MatrixBase, seed: int = 0,
            domains: Domains | None = None) -> bool:
    """Quick test of a relation (used for diagnosis): equal at the random points."""
    return got.shape == want.shape and compare(got, want, seed=seed, prove=False,
                                               domains=domains,
                                               first_difference=True).equal is True


# --------------------------------------------------------------------------- readings

def readings(student: set[str], reference: set[str],
             aliases: dict[str, tuple[str, ...]]) -> list[dict[str, str]]:
    """One-to-one maps of the student's symbol names onto reference names, most literal first.

    Each student symbol may stand for itself or for any reference symbol whose alias list
    holds its name.  Maps sending a symbol outside the reference (and its aliases' keys) are
    only kept for the literal reading.
    """
    names = sorted(student)
    options = []
    for name in names:
        choices = [name] if name in reference or name not in _alias_names(aliases) else []
        choices += [ref for ref, alias in aliases.items() if name in alias and ref != name]
        options.append(choices or [name])
    found = []
    for combo in product(*options):
        if len(set(combo)) != len(combo):
            continue
        found.append(dict(zip(names, combo)))
        if len(found) >= MAX_READINGS:
            break
    found.sort(key=lambda m: sum(k != v for k, v in m.items()))
    return found


def _alias_names(aliases: dict[str, tuple[str, ...]]) -> set[str]:
    return {n for names in aliases.values() for n in names}


def apply_reading(value: sp.MatrixBase, reading: dict[str, str]) -> sp.MatrixBase:
    swap = {sp.Symbol(k): sp.Symbol(v) for k, v in reading.items() if k != v}
    return value.xreplace(swap) if swap else value


def rule_value(value: str) -> sp.Expr:
    """The value of a specialisation ``s = v``: a symbol (``ka``) or a number (``1``)."""
    return sp.Symbol(value) if value.isidentifier() else sp.Rational(value)


def specialised(value: sp.MatrixBase, rules: tuple[tuple[str, str], ...],
                applied: tuple[int, ...]) -> sp.MatrixBase:
    """``value`` with the specialisations ``rules[k]`` for each ``k`` in ``applied``, in turn."""
    for k in applied:
        name, replacement = rules[k]
        value = value.xreplace({sp.Symbol(name): rule_value(replacement)})
    return value


def specialisation(rules: tuple[tuple[str, str], ...],
                   got_symbols: Callable[[tuple[int, ...]], set[str]],
                   want_symbols: Callable[[tuple[int, ...]], set[str]]) -> tuple[int, ...]:
    """Which accepted specialisations ``s = v`` apply, by index: each in turn, unless both
    sides keep ``s`` general (or neither has it).  ``*_symbols(applied)`` are the names in
    each side with the rules ``applied`` so far."""
    applied: tuple[int, ...] = ()
    for k, (name, _) in enumerate(rules):
        if (name in got_symbols(applied)) != (name in want_symbols(applied)):
            applied += (k,)
    return applied


def rule_notes(rules: tuple[tuple[str, str], ...], applied: tuple[int, ...]) -> list[str]:
    """What a report says of the specialisations ``applied``: "the special case link = 1"."""
    return [f"the special case {rules[k][0]} = {rules[k][1]}" for k in applied]


def names(value: sp.MatrixBase) -> set[str]:
    return {s.name for s in value.free_symbols}


def reading_note(reading: dict[str, str]) -> list[str]:
    moved = {k: v for k, v in reading.items() if k != v}
    if not moved:
        return []
    return ["read " + ", ".join(f"{k} as {v}" for k, v in sorted(moved.items()))]


def few_entries(want: sp.MatrixBase) -> int:
    """How many entries a value may be off and still count as a near variant of ``want``: a
    quarter of its nonzero entries, at least one."""
    return max(1, sum(1 for e in want if e != 0) // 4)


def constant_factor(got: sp.MatrixBase, want: sp.MatrixBase,
                    domains: Domains | None = None) -> sp.Expr | None:
    for g, w in zip(got, want):
        if w != 0 and g != 0:
            factor = sp.cancel(g / w)
            if (factor.free_symbols or factor in (1, -1, 0) or not factor.is_number
                    or factor.has(sp.nan, sp.zoo, sp.oo, -sp.oo)):
                return None
            return factor if matches(got, factor * want, domains=domains) else None
    return None


