"""The sealed key: what the student kit knows of the answers, and judging against it.

The kit carries no reference answer.  For every value the full grader compares a student's
with -- each answer, each intermediate step, each catalogued mistake -- the key holds salted
hashes of its values at a few points, entry by entry, under every specialisation the question
accepts (``link = 1``).  A student's value is evaluated at the same points and hashed the same
way: equal hashes are equal values there, so an entry that agrees at every point is right.

Structural diagnoses transform the student's value, never the answer: negated, transposed,
a symbol put back where the answer has it.  A scale factor is found by hashing values
divided by one entry's value at the first point, so the factor itself is never known.  A
number within a tolerance is found on a grid of cells in log scale (two levels fine, so the
edge of the tolerance is within a 1/8192 of it of the full grader's).

The points are no secret (they follow from the key's salt, so a symbol that is no reference
symbol gets a value too), and the key is no stronger than ``check`` itself: it answers "is
this candidate right?" for any candidate and nothing else.  What a candidate may be is not
limited, so a program that tries candidates learns what ``check`` would tell it, faster.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, replace
from decimal import ROUND_HALF_EVEN, Decimal, localcontext
from functools import cached_property
from pathlib import Path
from typing import Any

import mpmath
import sympy as sp

from autograder.authoring.assignment import Assignment, AssignmentError, Part, Question, Step
from autograder.judging.judge import (POINTS, EntryDiff, Judgements, StepCheck, Verdict, _credit,
                              _has_float, _reading_note, _specialised, apply_reading, names,
                              rationalise, readings, rule_notes, screen, specialisation,
                              specialised, undecided, zeros_missed)
from autograder.judging.kinds import Outcome, as_compared, as_matrix, coerce, kind_of, shape_words

FORMAT = 1
DIGITS = 30  # significant digits a value is hashed at
WORKING = 50  # digits a value that is not rational is evaluated to
ZERO = Decimal("1e-40")  # smaller than this counts as 0 (a numeric evaluation of 0)
COARSE = 16  # tolerance / cell ratio of a number's coarse grid
FINE = 256  # fine cells per coarse cell at the edges of the tolerance
FLOAT_CELL = 1e-12  # the relative width of a float cell
PLACEHOLDER = sp.Symbol("sealed")  # a nonzero entry of a stand-in for a sealed value


# --------------------------------------------------------------------------- values and hashes

def _decimal(value: Any) -> Decimal:
    if isinstance(value, sp.Rational):
        with localcontext() as ctx:
            ctx.prec = 2 * DIGITS
            return Decimal(value.p) / Decimal(value.q)
    return Decimal(str(sp.Float(value, WORKING)))


def _digits(value: Decimal, exact: bool = False) -> str:
    """``value`` to 30 significant digits; a value evaluated numerically (not ``exact``)
    below 1e-40 is 0 (the noise of an evaluated 0)."""
    if value == 0 or not exact and abs(value) < ZERO:
        return "0"
    with localcontext() as ctx:
        ctx.prec, ctx.rounding = DIGITS, ROUND_HALF_EVEN
        return format((+value).normalize(), "e")


def canonical(value: Any) -> str:
    """An evaluated entry as the key hashes it: 30 significant digits (real, then imaginary
    part), ``0``, or ``undefined`` at a pole."""
    if not isinstance(value, sp.Basic) or value.has(sp.nan, sp.zoo, sp.oo, -sp.oo) \
            or not value.is_number:
        return "undefined"
    if value.is_Rational:
        return _digits(_decimal(value), exact=True)
    real, imaginary = (_digits(_decimal(p)) for p in value.as_real_imag())
    return real if imaginary == "0" else f"{real}{imaginary}i"


def near_rounding_edge(value: Any) -> bool:
    """Whether an evaluated reference value lies so near the edge between two roundings, or
    so near 0, that an equal value evaluated another way might hash differently."""
    if not isinstance(value, sp.Basic) or not value.is_number:
        return False  # undefined at every salt alike (a mistake's 1/0): hashed as such
    parts = [value] if value.is_Rational else list(value.as_real_imag())
    for part in parts:
        number = _decimal(part)
        if number == 0:
            continue
        if abs(number) < Decimal("1e-30"):
            return True
        exponent = number.adjusted() - DIGITS + 1
        with localcontext() as ctx:
            ctx.prec = 2 * DIGITS
            scaled = abs(number).scaleb(-exponent)
            fraction = scaled - scaled.to_integral_value(rounding="ROUND_FLOOR")
            if abs(fraction - Decimal("0.5")) < Decimal("1e-9"):
                return True
    return False


def grid_position(size: Any, tolerance: float) -> Any:
    """Where a positive number is on a tolerance's grid, in coarse cells: cell k holds the
    numbers from (1 + tolerance/16)**k to (1 + tolerance/16)**(k + 1)."""
    return sp.N(sp.log(size) / sp.log(1 + sp.Rational(str(tolerance)) / COARSE), WORKING)


class Seal:
    """The key's salt, its points, and how a value is evaluated and hashed there.  Both the
    kit (on students' values) and ``graspgrade kit`` (on the reference's) hash through it."""

    def __init__(self, salt: str) -> None:
        self.salt = salt
        self._values: dict[tuple[sp.Basic, int], Any] = {}

    def digest(self, *parts: object, size: int = 24) -> str:
        text = "\x1f".join(str(p) for p in (self.salt, *parts))
        return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:size]

    def value_of(self, name: str, k: int) -> sp.Rational:
        """Symbol ``name``'s value at point ``k``: a rational between 0.5 and 10 (as the
        full grader's points), the same for every symbol of that name."""
        h = hashlib.sha256(f"{self.salt}\x1fpoint\x1f{name}\x1f{k}".encode(
            "utf-8", "surrogatepass")).digest()
        top = 10**6 + int.from_bytes(h[:8], "big") % (9 * 10**6 + 1)
        bottom = 10**6 + int.from_bytes(h[8:16], "big") % (10**6 + 1)
        return sp.Rational(top, bottom)

    def at(self, entry: sp.Basic, k: int) -> Any:
        """``entry`` evaluated at point ``k``: exact when rational, else to 50 digits."""
        slot = (entry, k)
        if slot not in self._values:
            point = {s: self.value_of(s.name, k) for s in entry.free_symbols}
            value = entry.xreplace(point) if point else entry
            if not value.is_Rational and value.is_number and \
                    not value.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
                value = sp.N(value, WORKING)
            self._values[slot] = value
        return self._values[slot]

    def values(self, entry: sp.Basic) -> list[Any]:
        return [self.at(entry, k) for k in range(POINTS)]

    def zero(self, context: str, index: int) -> str:
        return self.digest("entry", context, index, "|".join(["0"] * POINTS))

    def whole(self, context: str, value: sp.MatrixBase) -> str:
        rows = ["|".join(canonical(v) for v in self.values(e)) for e in value]
        return self.digest("whole", context, f"{value.rows}x{value.cols}", *rows)

    def ratios(self, value: sp.MatrixBase, by: int) -> list[list[Any]] | None:
        """Each entry's values divided by entry ``by``'s at the first point (None when that
        is 0 or undefined): what a value and any constant times it share."""
        unit = self.at(value[by], 0)
        if unit == 0 or canonical(unit) == "undefined":
            return None

        def ratio(entry: sp.Basic, k: int) -> Any:
            quotient = self.at(entry, k) / unit
            return quotient if quotient.is_Rational else sp.N(quotient, WORKING)

        return [[ratio(e, k) for k in range(POINTS)] for e in value]

    def hashed(self, context: str, index: int, values: list[Any]) -> str:
        """The hash of one entry's values at the points."""
        return self.digest("entry", context, index, "|".join(canonical(v) for v in values))

    def near(self, context: str, index: int, k: int, value: Any, offset: int = 0) -> str | None:
        """The hash of the float cell (a relative 1e-12 wide) a nonzero value at point ``k``
        is in, ``offset`` cells on; None for 0 or a value that is not a real number."""
        number = sp.N(value, DIGITS)
        if not number.is_number or not number.is_real or number == 0:
            return None
        with mpmath.workdps(DIGITS):
            cell = int(mpmath.floor(mpmath.log(abs(mpmath.mpf(number))) /
                                    mpmath.log1p(FLOAT_CELL))) + offset
        return self.digest("near", context, index, k, "+" if number > 0 else "-", cell,
                           size=12)

    def evaluated(self) -> list[Any]:
        """Every value evaluated so far (the builder checks none is near a rounding edge)."""
        return list(self._values.values())

    def cells(self, context: str, value: Any, tolerance: float) -> tuple[str, str]:
        """The hashes of the coarse and the fine grid cell a nonzero real number is in."""
        sign = "+" if value > 0 else "-"
        position = grid_position(abs(value), tolerance)
        coarse, fine = int(sp.floor(position)), int(sp.floor(position * FINE))
        return (self.digest("coarse", context, sign, coarse),
                self.digest("fine", context, sign, fine))


# --------------------------------------------------------------------------- the key

@dataclass(frozen=True)
class Variant:
    """One sealed value under one set of specialisations."""

    symbols: frozenset[str]
    entries: tuple[str, ...] = ()
    near: tuple[tuple[str | None, ...], ...] = ()  # per entry, per point: its float cell
    constant: frozenset[int] = frozenset()  # entries that depend on no symbol
    scaled: tuple[int, tuple[str, ...], tuple] | None = None  # (divided by, hashes, cells)
    swaps: dict[str, str] | None = None  # "old new" -> whole hash, both the answer's symbols

    @classmethod
    def read(cls, raw: dict) -> "Variant":
        scaled = raw.get("scaled")
        return cls(frozenset(raw["symbols"]), tuple(raw.get("entries", ())),
                   tuple(tuple(cells) for cells in raw.get("near", ())),
                   frozenset(raw.get("constant", ())),
                   (scaled[0], tuple(scaled[1]), tuple(tuple(c) for c in scaled[2]))
                   if scaled else None, raw.get("swaps"))


@dataclass(frozen=True)
class Sealed:
    """A sealed matrix value (an answer, a step, a catalogued mistake) and its variants by
    the specialisations applied (``"0,2"``: the first and the third)."""

    context: str
    shape: tuple[int, int]
    variants: dict[str, Variant]
    codes: tuple[str, ...] = ()  # a catalogued mistake's
    defines: tuple[str, ...] = ()  # a step that names the chain's symbols: those names

    def variant(self, applied: tuple[int, ...]) -> Variant:
        return self.variants[",".join(map(str, applied))]

    @classmethod
    def read(cls, context: str, raw: dict) -> "Sealed":
        return cls(context, tuple(raw["shape"]),
                   {k: Variant.read(v) for k, v in raw["variants"].items()},
                   tuple(raw.get("codes", ())), tuple(raw.get("defines") or ()))


class KeyDamaged(AssignmentError):
    """The kit's key is missing, corrupt or another assignment's (said as an assignment's
    problem is: one line, no traceback)."""


class SealedKey:
    """The kit's sealed key, read from its JSON.  It stands where the full grader's
    :class:`autograder.authoring.catalogue.Expected` does: ``answer`` and ``step`` give stand-ins that
    have the value's shape and zero pattern (from the hashes) and nothing else."""

    def __init__(self, document: dict) -> None:
        if document.get("format") != FORMAT:
            raise ValueError(f"a sealed key of format {document.get('format')!r}; this kit "
                             f"reads format {FORMAT}")
        self.document = document
        self.seal = Seal(document["salt"])
        self.symbols = frozenset(document["symbols"])
        self.failures = {k: p.get("failures", {}) for k, p in document["parts"].items()}
        self.warnings: tuple[str, ...] = ()
        self._stand_ins: dict[tuple, Any] = {}
        self._read: dict[tuple, Any] = {}

    @classmethod
    def load(cls, path: Path, assignment: Assignment) -> "SealedKey":
        """The key at ``path``, which must be ``assignment``'s and whole."""
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
            if not isinstance(document, dict):
                raise ValueError("it is no JSON object")
            key = cls(document)
            parts = {f"{q.id}/{p.name}" for q in assignment.questions for p in q.parts}
            if key.assignment_id != assignment.id or set(key.document["parts"]) != parts:
                raise ValueError(f"it is not the key of {assignment.id!r} as its toml says")
            key.check(assignment)
        except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as exc:
            raise KeyDamaged(f"the kit's sealed key {path.name} cannot be used ({exc}); "
                             "install the kit again from the file your course gave you") \
                from None
        return key

    def part(self, qid: str, part: str) -> dict:
        return self.document["parts"][f"{qid}/{part}"]

    def check(self, assignment: Assignment) -> None:
        """Raise ValueError unless every sealed value is whole: each variant holds a hash and
        float cells for every entry (a truncated key would fail only midway through)."""
        for question in assignment.questions:
            for part in question.parts:
                raw = self.part(question.id, part.name)
                if "answer" not in raw:
                    continue
                sealed = [self.target(question.id, part.name),
                          *self.catalog(question.id, part.name),
                          *(self.step_target(question.id, part.name, key, i)
                            for key, found in raw.get("steps", {}).items()
                            for i in range(len(found)))]
                subsets = len(raw["rules"])
                for value in sealed:
                    size = value.shape[0] * value.shape[1]
                    if len(value.variants) != 2 ** subsets or any(
                            len(v.entries) != size or len(v.near) != size
                            or any(len(c) != POINTS for c in v.near)
                            for v in value.variants.values()):
                        raise ValueError(f"{value.context} is not whole")

    def _once(self, slot: tuple, read: Any) -> Any:
        if slot not in self._read:
            self._read[slot] = read()
        return self._read[slot]

    def target(self, qid: str, part: str) -> Sealed:
        return self._once(("answer", qid, part), lambda: Sealed.read(
            f"{qid}/{part}", self.part(qid, part)["answer"]))

    def catalog(self, qid: str, part: str) -> list[Sealed]:
        return self._once(("catalog", qid, part), lambda: [
            Sealed.read(f"{qid}/{part}", raw) for raw in self.part(qid, part).get("catalog", [])])

    def step_target(self, qid: str, part: str, key: str, index: int) -> Sealed | None:
        found = self.part(qid, part).get("steps", {}).get(key, [])
        return self._once(("step", qid, part, key, index), lambda: Sealed.read(
            f"{qid}/{part}/{key}/{index}", found[index]) if index < len(found) else None)

    def answer(self, qid: str, part: str) -> Any:
        """A stand-in of the answer: its shape for wording, its zeros for pruning."""
        raw = self.part(qid, part)
        slot = (qid, part)
        if slot not in self._stand_ins:
            if "answer" in raw:
                stand_in = self.stand_in(self.target(qid, part), tuple(raw["rules"]))
                self._stand_ins[slot] = stand_in[0] if raw["scalar"] else stand_in
            else:
                self._stand_ins[slot] = sp.zeros(*raw["shape"]) if raw["shape"] else \
                    PLACEHOLDER
        return self._stand_ins[slot]

    def step(self, qid: str, part: str, key: str, index: int) -> Any:
        target = self.step_target(qid, part, key, index)
        if target is None:
            return None
        if target.defines:
            return sp.ImmutableMatrix([sp.Symbol(n) for n in target.defines])
        return self.stand_in(target, tuple(self.part(qid, part)["rules"]))

    def stand_in(self, target: Sealed, rules: tuple[tuple[str, str], ...]) -> sp.ImmutableMatrix:
        """A matrix of ``target``'s shape: 0 where it is 0; where it is 0 only once every
        specialisation is applied, a difference that those specialisations make 0; else a
        placeholder symbol."""
        general = target.variant(())
        special = target.variant(tuple(range(len(rules))))
        entries = []
        for i in range(target.shape[0] * target.shape[1]):
            if general.entries[i] == self.seal.zero(target.context, i):
                entries.append(sp.Integer(0))
            elif rules and special.entries[i] == self.seal.zero(target.context, i):
                name, value = rules[0]
                entries.append(sp.Symbol(name) - _specialised(value))
            else:
                entries.append(PLACEHOLDER)
        return sp.ImmutableMatrix(*target.shape, entries)

    @cached_property
    def assignment_id(self) -> str:
        return self.document["assignment"]


# --------------------------------------------------------------------------- judging

KIT_ONLY = ("this answer is judged when you hand it in: judging it needs the reference, "
            "which the kit does not carry")


class SealedJudgements(Judgements):
    """:class:`autograder.judging.judge.Judgements` against a sealed key: the same verdicts, mistakes
    and steps, found by hash.  Binding, tracing and scoring use it unchanged."""

    def __init__(self, assignment: Assignment, key: SealedKey) -> None:
        super().__init__(assignment, key)
        self.key, self.seal = key, key.seal

    # ----------------------------------------------------------------- comparing by hash

    def _states(self, got: sp.MatrixBase, context: str, hashes: tuple[str, ...],
                near: tuple, values: Any = None) -> Any:
        """Per entry, as the full grader's comparison at points decides: "same", "differs",
        or "undefined" (a pole or nan at a point).  With floats in ``got``, an entry within a
        relative 1e-12 of the sealed one at every point (one float cell either way, so up
        to 2e-12) is the same, and an entry that should be 0 must be within 1e-12 of the
        largest.  ``values`` (per entry, per point) are compared instead of ``got``'s own."""
        floats = bool(near) and _has_float(got)
        values = values or [self.seal.values(e) for e in got]
        sizes = None
        for i, found in enumerate(values):
            if self.seal.hashed(context, i, found) == hashes[i]:
                yield "same"
                continue
            if any(canonical(v) == "undefined" for v in found):
                yield "undefined"
                continue
            if floats:
                if sizes is None:
                    sizes = [max([abs(n) for n in (sp.N(v[k], DIGITS) for v in values)
                                  if n.is_number] + [sp.Integer(1)]) for k in range(POINTS)]
                if self._within_cells(context, i, found, near[i], sizes):
                    yield "same"
                    continue
            yield "differs"

    def _within_cells(self, context: str, index: int, found: list[Any], cells: tuple,
                      sizes: list[Any]) -> bool:
        for k, value in enumerate(found):
            number = sp.N(value, DIGITS)
            if not number.is_number or not number.is_real:
                return False
            if cells[k] is None:
                if abs(number) > sizes[k] / 10**12:
                    return False
            elif cells[k] not in {self.seal.near(context, index, k, number, d)
                                  for d in (-1, 0, 1)}:
                return False
        return True

    def _agree(self, got: sp.MatrixBase, target: Sealed, variant: Variant
               ) -> tuple[bool | None, tuple[tuple[int, int], ...]]:
        """True, False, or None (undecided: no entry differs, some are undefined, as the
        full grader's proof then fails), with the undefined entries."""
        if got.shape != target.shape:
            return False, ()
        undefined = []
        for i, state in enumerate(self._states(got, target.context, variant.entries,
                                               variant.near)):
            if state == "differs":
                return False, ()
            if state == "undefined":
                undefined.append(divmod(i, got.cols))
        return (None if undefined else True), tuple(undefined)

    def _matches(self, got: sp.MatrixBase, target: Sealed, variant: Variant) -> bool:
        return self._agree(got, target, variant)[0] is True

    def _differing(self, got: sp.MatrixBase, target: Sealed, variant: Variant
                   ) -> list[tuple[int, int]]:
        return [divmod(i, got.cols) for i, state in enumerate(
            self._states(got, target.context, variant.entries, variant.near))
            if state == "differs"]

    def _specialise(self, got: sp.MatrixBase, target: Sealed, question: Question
                    ) -> tuple[sp.MatrixBase, Variant, list[str]]:
        rules = question.specialisations
        applied = specialisation(rules, lambda a: names(specialised(got, rules, a)),
                                 lambda a: set(target.variant(a).symbols))
        return (specialised(got, rules, applied), target.variant(applied),
                rule_notes(rules, applied))

    def _equal(self, got: sp.MatrixBase, target: Sealed, question: Question, *,
               literal: bool = False) -> tuple[bool | None, tuple, dict[str, str], list[str]
                                               ] | None:
        """The first reading and specialisation under which ``got`` is ``target`` (True), or
        failing that the first under which it is undecided (None), with the undefined
        entries, the reading and the notes that say what was used."""
        student = names(got)
        known = set(self.key.symbols) | set(target.variant(()).symbols)
        options = [{n: n for n in student}] if literal else readings(
            student, known, self.assignment.aliases)
        candidates = [(rationalise(got), "floats read as exact rationals (within 1e-12)")]
        if _has_float(got):
            candidates.append((got, "floats equal the exact answer within a relative 1e-12"))
        undecided = None
        for reading in options:
            for value, float_note in candidates:
                g, variant, applied = self._specialise(apply_reading(value, reading), target,
                                                       question)
                agreed, undefined = self._agree(g, target, variant)
                notes = _reading_note(reading) + [f"accepted {a}" for a in applied]
                notes += [float_note] if _has_float(got) else []
                if agreed:
                    return True, (), reading, notes
                if agreed is None and undecided is None:
                    undecided = None, undefined, reading, notes
        return undecided

    def _primary(self, got: sp.MatrixBase, target: Sealed, question: Question
                 ) -> tuple[sp.MatrixBase, Variant, dict[str, str]]:
        """The reading a wrong value is explained under, as the full grader chooses it."""
        student = names(got)
        own = set(target.variant(()).symbols) | {n for n, _ in question.specialisations}
        options = readings(student, set(self.key.symbols) | own, self.assignment.aliases)
        best = next((r for r in options if set(r.values()) <= own),
                    next((r for r in options if set(r.values()) <= self.key.symbols),
                         options[0]))
        g, variant, _ = self._specialise(apply_reading(rationalise(got), best), target,
                                         question)
        return g, variant, best

    def _is_scaled(self, got: sp.MatrixBase, target: Sealed, variant: Variant) -> bool:
        """``got`` is a constant other than 1 and -1 times the value: its values divided by
        one entry's are the value's divided by the same entry's."""
        if variant.scaled is None or got.shape != target.shape:
            return False
        by, hashes, near = variant.scaled
        ratios = self.seal.ratios(got, by)
        return ratios is not None and all(state == "same" for state in self._states(
            got, f"scaled:{target.context}", hashes, near, ratios)) and not (
            self._matches(got, target, variant) or self._matches(-got, target, variant))

    def _nonzero(self, target: Sealed, variant: Variant) -> int:
        return sum(1 for i, h in enumerate(variant.entries)
                   if h != self.seal.zero(target.context, i))

    # ----------------------------------------------------------------- the judge's hooks

    def _accept(self, value: Any, question: Question, part: Part, *,
                literal: bool = False) -> Verdict | None:
        stand_in = self.key.answer(question.id, part.name)
        refused, got_raw = screen(value, question, part, self.assignment, stand_in)
        if refused:
            return refused
        if not kind_of(part).symbolic:
            return self._by_kind(got_raw, question, part)
        got = as_compared(got_raw)
        if zeros_missed(got, as_compared(stand_in), question):
            return None
        target = self.key.target(question.id, part.name)
        found = self._equal(got, target, question, literal=literal)
        if found is None:
            return None
        agreed, undefined, reading, notes = found
        if agreed is None:
            return undecided(question, part, undefined)
        return Verdict(question.id, part.name, "correct", 1.0, notes=tuple(notes),
                       reading={k: v for k, v in reading.items() if k != v})

    def _differences(self, value: Any, question: Question, part: Part) -> tuple[EntryDiff, ...]:
        got = as_compared(coerce(part, value))
        target = self.key.target(question.id, part.name)
        return self._diff(got, target, target.variant(()), part)

    def _diff(self, got: sp.MatrixBase, target: Sealed, variant: Variant,
              part: Part) -> tuple[EntryDiff, ...]:
        place = kind_of(part).place
        return tuple(EntryDiff(i, j, got[i, j], None, place(i, j))
                     for i, j in self._differing(got, target, variant))

    def _diagnose(self, value: Any, question: Question, part: Part) -> Verdict:
        got = as_compared(coerce(part, value))
        target = self.key.target(question.id, part.name)
        g, variant, reading = self._primary(got, target, question)
        rules = question.specialisations
        codes: list[str] = []
        details: list[str] = []

        def add(*found: str) -> None:
            codes.extend(c for c in found if c not in codes)

        for entry in self.key.catalog(question.id, part.name):
            applied = specialisation(rules, lambda a: names(specialised(g, rules, a)),
                                     lambda a, e=entry: set(e.variant(a).symbols))
            if self._matches(g, entry, entry.variant(applied)):
                add(*entry.codes)
        computed = list(codes)
        code = self.assignment.relation_code
        if code("negated") and self._matches(-g, target, variant):
            add(code("negated"))
        if code("transposed") and self._matches(g.T, target, variant):
            add(code("transposed"))
        if code("scaled") and self._is_scaled(g, target, variant):
            add(code("scaled"))
        swapped = code("symbol-swap")
        if swapped and (not codes or swapped in codes):
            swap = self._substitution(g, target, variant)
            if swap:
                add(swapped)
                details.append(f"{swap[1]} stands where {swap[0]} belongs")
        missing = sorted(variant.symbols - names(g))
        numbers_for_symbols = any(x.is_number and x != 0 and i not in variant.constant
                                  for i, x in enumerate(g))
        if code("numbers-for-symbols") and not codes and missing and numbers_for_symbols:
            add(code("numbers-for-symbols"))
            details.append("missing symbols: " + ", ".join(missing))
        return Verdict(question.id, part.name, "incorrect", _credit(question, computed or codes),
                       tuple(codes), tuple(details), (), tuple(_reading_note(reading)),
                       {k: v for k, v in reading.items() if k != v},
                       self._diff(g, target, variant, part))

    def _substitution(self, got: sp.MatrixBase, target: Sealed,
                      variant: Variant) -> tuple[str, str] | None:
        """The first symbol ``old`` of the answer that ``got`` has ``new`` in place of: a
        swap between two of the answer's symbols is looked up; for any other ``new``, ``got``
        with ``new`` put back as ``old`` must be the answer."""
        pool = sorted({*self.key.symbols, *names(got)})
        whole = self.seal.whole(target.context, got)
        for old in sorted(variant.symbols):
            for new in pool:
                if new == old:
                    continue
                if new in variant.symbols:
                    if (variant.swaps or {}).get(f"{old} {new}") == whole:
                        return old, new
                elif old not in names(got) and self._matches(
                        got.xreplace({sp.Symbol(new): sp.Symbol(old)}), target, variant):
                    return old, new
        return None

    def _near(self, value: Any, question: Question, part: Part) -> bool:
        target = self.key.target(question.id, part.name)
        got, variant, _ = self._specialise(rationalise(as_compared(coerce(part, value))),
                                           target, question)
        if self._matches(-got, target, variant) or self._matches(got.T, target, variant):
            return True
        if self._is_scaled(got, target, variant):
            return True
        few = max(1, self._nonzero(target, variant) // 4)
        return len(self._differing(got, target, variant)) <= few

    def _check_step(self, value: Any, want: Any, step: Step, question: Question,
                    part: Part) -> StepCheck | None:
        got = as_matrix(value)
        if got is None:
            return None
        target = self.key.step_target(question.id, part.name, step.key, step.index)
        forms = [(got, [])] + ([(got.T, ["read as its transpose"])] if step.transpose else [])
        for form, note in forms:
            if form.shape == target.shape:
                found = self._equal(form, target, question)
                if found is not None and found[0]:
                    return StepCheck(True, notes=tuple(note + found[3]))
        same = [(form, note) for form, note in forms if form.shape == target.shape]
        if not same:
            rows, cols = target.shape
            return StepCheck(False, shape_problem=f"is {shape_words(got)}, where "
                                                  f"a {rows}x{cols} matrix belongs")
        form, note = same[0]
        g, variant, reading = self._primary(form, target, question)
        cells = tuple(self._differing(g, target, variant))
        return StepCheck(False, cells, tuple(g[c] for c in cells), (),
                         tuple(note + _reading_note(reading)))

    def answer_names(self, question: Question, part: Part) -> set[str]:
        return set(self.key.target(question.id, part.name).variant(()).symbols)

    # ----------------------------------------------------------------- the other kinds

    def _by_kind(self, got: Any, question: Question, part: Part) -> Verdict:
        """Numbers, integers and tables by hash; a checked answer needs the reference."""
        if part.checker:
            return Verdict(question.id, part.name, "needs-review", notes=(KIT_ONLY,))
        raw = self.key.part(question.id, part.name)
        context = f"{question.id}/{part.name}"
        outcome = self._outcome(got, raw["value"], context, part)
        if outcome.correct:
            return Verdict(question.id, part.name, "correct", 1.0, details=outcome.details,
                           notes=outcome.notes)
        codes: list[str] = []
        for entry in raw.get("catalog", []):
            if self._outcome(got, entry["value"], context, part).correct:
                codes.extend(c for c in entry["codes"] if c not in codes)
        computed = list(codes)
        negated = self.assignment.relation_code("negated")
        if negated and kind_of(part).signed and \
                self._outcome(-got, raw["value"], context, part).correct:
            codes.append(negated)
        kind = kind_of(part)
        diff = tuple(replace(d, place=kind.place(d.row, d.col)) for d in outcome.diff)
        return Verdict(question.id, part.name, "incorrect", _credit(question, computed or codes),
                       tuple(codes), outcome.details, notes=outcome.notes, diff=diff)

    def _outcome(self, got: Any, sealed: dict, context: str, part: Part) -> Outcome:
        if part.kind == "table":
            return self._table(got, sealed, context)
        wrong = Outcome(False, (EntryDiff(0, 0, got, None),))
        if part.kind == "integer":
            return Outcome(True) if self.seal.digest("integer", context, int(got)) == \
                sealed["exact"] else wrong
        number = sp.N(got, DIGITS)
        if not number.is_real:
            return wrong
        exact = self.seal.digest("number", context, canonical(sp.N(got, WORKING)))
        if exact == sealed["exact"]:
            return Outcome(True)
        inside = abs(number) <= part.tolerance and \
            self.seal.digest("zero", context) == sealed.get("zero")
        if not inside and number != 0 and part.tolerance:
            coarse, fine = self.seal.cells(context, number, part.tolerance)
            inside = coarse in sealed["coarse"] or fine in sealed["fine"]
        if inside:
            return Outcome(True, notes=(f"within the tolerance of {part.tolerance:g}",))
        return wrong

    def _table(self, got: Any, sealed: dict, context: str) -> Outcome:
        booleans = all(isinstance(e, sp.logic.boolalg.BooleanAtom) for row in got for e in row)
        form = "feasible" if booleans else "cell"
        cells = sealed[form]
        if (len(got), len(got[0])) != (len(cells), len(cells[0])):
            return Outcome(False)
        diff = tuple(EntryDiff(i, j, got[i][j], None, f"({i + 1},{j + 1})")
                     for i in range(len(cells)) for j in range(len(cells[0]))
                     if self.seal.digest(form, context, i, j, got[i][j]) != cells[i][j])
        notes = ("read as a table of feasible (True) / infeasible (False)",) if booleans else ()
        return Outcome(not diff, diff, notes)
