"""Load and validate an assignment.toml into plain dataclasses."""

from __future__ import annotations

import ast
import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from datetime import datetime
from pathlib import Path, PurePosixPath
from typing import Any

from assignment import DEFAULT, bundled
from autograder.authoring.references import ReferenceProblem, load_module, locate
from autograder.judging.kinds import BUILTIN, Kind, KindError, kind_of_module

RELATIONS = {
    "negated": "every entry has the opposite sign",
    "transposed": "it is the transpose",
    "scaled": "it is a constant multiple",
    "symbol-swap": "one symbol stands where another belongs",
    "numbers-for-symbols": "numbers stand where symbols belong",
    "one-term": "it is one term alone of the sum the reference's answer is",
}
"""The structural relations to the right answer by which a mistake can be recognised,
without the reference computing it (a mistake may also, or instead, name a switch of the
reference functions)."""


NEEDS_REVIEW_POINTS = ("zero", "full")
"""What Gradescope's results.json gives a question that waits for a person, until one
grades it: none of its points, or all of them."""


class AssignmentError(ValueError):
    """The assignment file is unreadable or describes something the grader cannot grade."""


@dataclass(frozen=True)
class Part:
    """One graded value of a question (most questions have one part)."""

    name: str
    title: str
    points: float
    reference: str
    kind: str  # its kind's name, as the toml says it
    names: tuple[str, ...]
    answer_kind: Kind = field(repr=False, compare=False, default=BUILTIN["matrix"])
    options: dict[str, Any] = field(default_factory=dict)  # the kind's own fields
    components: tuple[str, ...] = ()  # numbers that, together, answer it (omegax_t, ...)
    prose: bool = False  # with no value, the hand-in's prose for its question goes to a person
    kit: str = "check"  # "hidden": the student kit's key leaves it out (judged at hand-in)

    @property
    def assembled(self) -> str:
        """The name the value made of ``components`` goes by."""
        return _joined(self.components)


def _joined(components: tuple[str, ...]) -> str:
    """The components' names, joined (``omegax_t, omegay_t, omegaz_t``)."""
    return ", ".join(components)


@dataclass(frozen=True)
class Mistake:
    """A mistake the grader can name: its sentence, and how it is recognised — a keyword
    ``switch`` the reference functions take (the reference recomputed with the mistake in
    it), a structural ``relation`` to the right answer (:data:`RELATIONS`), or both."""

    code: str
    text: str
    switch: str | None = None
    relation: str | None = None


@dataclass(frozen=True)
class Step:
    """One intermediate of a question's computation, as students name it.

    ``key`` is what the reference result's ``steps()`` calls it; ``instance`` is which of the
    chain's instances it belongs to (the left or the right finger, say), or None for a step
    the instances share.  ``names`` are the variable names students give it, most usual first.
    """

    key: str
    instance: str | None
    what: str
    names: tuple[str, ...]
    transpose: bool = False  # the transpose is an accepted way of writing it
    index: int = 0  # which of the reference's per-instance values
    defines: bool = False  # a vector of symbols: the student's names for the reference's

    @property
    def id(self) -> str:
        return self.key if self.instance is None else f"{self.key}[{self.instance}]"


@dataclass(frozen=True)
class Chain:
    """The steps of a computation, in the order the reference computes them."""

    id: str
    steps: tuple[Step, ...]
    end: str  # why the answer does not follow from the last steps: "{answer} is not their sum"


@dataclass(frozen=True)
class Question:
    id: str
    title: str
    points: float
    parts: tuple[Part, ...]
    file_hints: tuple[str, ...] = ()
    specialisations: tuple[tuple[str, str], ...] = ()
    partial: dict[str, float] = field(default_factory=dict)
    chain: Chain | None = None
    output_hints: tuple[str, ...] = ()  # words of a printed line that states the answer
    bonus: bool = False  # its points add to the score but not to the maximum
    headings: tuple[str, ...] = ()  # other ids a hand-in's headings may give it (a misprint)

    def part(self, name: str) -> Part:
        return next(p for p in self.parts if p.name == name)


@dataclass(frozen=True)
class Limits:
    """What a run of a submission's file may use."""

    time_s: float  # a script, or one notebook cell
    memory_mb: int
    output_kb: int
    notebook_s: float = 300.0  # a whole notebook
    packages: tuple[str, ...] = ()  # what its code may import besides Python's own and sympy
    answer_names: tuple[str, ...] = ()  # squashed names whose every value a script keeps


@dataclass(frozen=True)
class SymbolDomain:
    """Where a symbol's values lie (``[symbols] u = { min = "-pi/2", max = "pi/2" }``): an
    open interval, its ends as text (numbers, pi, + - * /), and whether it is positive.
    Answers are compared, and proved equal, there only."""

    low: str | None = None
    high: str | None = None
    positive: bool = False


@dataclass(frozen=True)
class Package:
    """A package the assignment's student code may use: how pip installs it (``numpy>=1.26``)
    and the name it is imported by."""

    requirement: str
    module: str


@dataclass(frozen=True)
class Environment:
    """What student code may use besides Python and sympy: ``packages`` (installed where it
    runs) and the course's ``files`` (paths beside the toml: helper modules, data), put
    beside each hand-in's own files unless it has a file of that name itself."""

    packages: tuple[Package, ...] = ()
    files: tuple[str, ...] = ()

    @property
    def requirements(self) -> tuple[str, ...]:
        return tuple(p.requirement for p in self.packages)


@dataclass(frozen=True)
class LatePolicy:
    """Points taken from late work, as fractions of the assignment's maximum: ``per_day``
    for each day or part of a day after ``due`` (when the upload time is known), ``flagged``
    when only a late flag is (Canvas marks files late but gives no time), at most ``cap``."""

    due: datetime | None = None
    per_day: float = 0.0
    flagged: float = 0.0
    cap: float = 1.0

    def fraction(self, late: bool, submitted: datetime | None) -> float | None:
        """The fraction taken, or None when a per-day penalty applies but the time is not
        known (a person decides)."""
        if submitted is not None and self.due is not None:
            days = math.ceil(max(0.0, (submitted - self.due).total_seconds()) / 86400)
            return min(self.cap, self.per_day * days)
        if not late:
            return 0.0
        if self.flagged or not self.per_day:
            return min(self.cap, self.flagged)
        return None


@dataclass(frozen=True)
class Assignment:
    id: str
    title: str
    limits: Limits
    reveal: bool
    aliases: dict[str, tuple[str, ...]]
    mistakes: dict[str, Mistake]
    questions: tuple[Question, ...]
    source: Path
    late: LatePolicy = LatePolicy()
    needs_review_points: str = "zero"  # one of NEEDS_REVIEW_POINTS
    kinds: dict[str, str] = field(default_factory=dict)  # its own kinds: name -> module
    environment: Environment = Environment()
    symbols: dict[str, SymbolDomain] = field(default_factory=dict)

    @property
    def step_names(self) -> dict[str, Step]:
        """Every name any question's steps go by, with its step: such a value is never bound
        as an answer."""
        return _step_names(self.questions)

    def question(self, qid: str) -> Question:
        for q in self.questions:
            if q.id == qid:
                return q
        raise KeyError(qid)

    def sentence(self, code: str, noun: str = "answer") -> str:
        """What a mistake code means, in the assignment's words, its ``{noun}`` the word
        for the answer it is about (its kind's noun: "matrix", "expression", "value")."""
        mistake = self.mistakes.get(code)
        return mistake.text.format(noun=noun) if mistake else code

    def relation_code(self, relation: str) -> str | None:
        """The assignment's code for a structural relation, if it declares one."""
        return next((m.code for m in self.mistakes.values() if m.relation == relation), None)

    @property
    def headings(self) -> dict[str, tuple[str, ...]]:
        """Each question's id with the other spellings a hand-in's headings may use."""
        return {q.id: (q.id, *q.headings) for q in self.questions}

    @property
    def max_score(self) -> float:
        """The points of every question but the bonus ones, which a score may add to it."""
        return sum(q.points for q in self.questions if not q.bonus)


def _step_names(questions: tuple[Question, ...]) -> dict[str, Step]:
    return {n: s for q in questions if q.chain for s in q.chain.steps for n in s.names}


@lru_cache(maxsize=4096)
def squashed(name: str) -> str:
    """A name as answer names are compared: letters and digits only, lower case
    (``Kb_total`` is ``kbtotal``).  Remembered: binding asks it of every part's names for
    every value of a hand-in, some hundred thousand times for a class."""
    return "".join(c for c in name if c.isalnum()).lower()


def file_questions(file: str, assignment: Assignment) -> frozenset[str]:
    """The questions a file's name points at: those with the longest matching hint
    (``Kb_soft.py`` → Q2, since "soft" is longer than "kb"; ``Kj_rolling.py`` → Q4, Q4r)."""
    stem = PurePosixPath(file).stem.lower()
    found: dict[str, int] = {}
    for question in assignment.questions:
        lengths = [len(h) for h in question.file_hints if h in stem]
        if lengths:
            found[question.id] = max(lengths)
    longest = max(found.values(), default=0)
    return frozenset(q for q, n in found.items() if n == longest)


def default_assignment_path() -> Path:
    """The bundled assignment graded when none is named (the data package says which)."""
    return bundled()[DEFAULT]


def find_assignment(spec: str) -> Path:
    """The assignment.toml that ``spec`` names: the file itself, a folder holding one, or a
    bundled assignment's name."""
    path = Path(spec)
    if path.is_file():
        return path
    if path.is_dir() and (path / "assignment.toml").is_file():
        return path / "assignment.toml"
    if spec in bundled():
        return bundled()[spec]
    where = "no assignment.toml in the folder" if path.is_dir() else "no such file"
    raise AssignmentError(f"{spec!r}: {where}, and no bundled assignment is named so (the "
                          f"bundled ones: {', '.join(bundled())})")


TOP = ("assignment", "aliases", "environment", "kinds", "symbols", "mistakes", "chain",
       "question", "late")
META = ("id", "title", "time_limit", "notebook_time_limit", "memory_limit_mb",
        "output_limit_kb", "reveal", "needs_review_points")
CHAIN = ("id", "instances", "end", "step")
STEP = ("id", "what", "names", "per_instance", "transpose", "defines")
PART = ("name", "title", "points", "reference", "kind", "names", "components", "prose", "kit")
QUESTION = (*PART, "id", "file_hints", "specialisations", "partial", "chain",
            "step_suffix", "output_hints", "bonus", "headings", "part")
MISTAKE = ("text", "switch", "relation")
"""The keys each table of an assignment.toml takes; any other is refused, so that a
misspelt one (``partail``) cannot be ignored in silence."""


def _known(table: Any, keys: tuple[str, ...], where: str) -> dict[str, Any]:
    """``table``, if it is a table whose keys are all among ``keys``."""
    if not isinstance(table, dict):
        raise AssignmentError(f"{where} must be a table, not {table!r}")
    for key in table:
        if key not in keys:
            near = difflib.get_close_matches(key, keys, n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise AssignmentError(f"{where}: unknown key '{key}'{hint} (it takes "
                                  f"{', '.join(keys)})")
    return table


def _need(table: dict[str, Any], key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if key not in table:
        raise AssignmentError(f"{where}: missing '{key}'")
    value = table[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise AssignmentError(f"{where}: '{key}' must be {_kind_name(kind)}, not {value!r}")
    return value


def _kind_name(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    return " or ".join(k.__name__ for k in kinds)


def _names(table: dict[str, Any], key: str, where: str) -> tuple[str, ...]:
    values = table.get(key, [])
    if not isinstance(values, list) or not all(isinstance(v, str) and v for v in values):
        raise AssignmentError(f"{where}: '{key}' must be a list of non-empty strings")
    return tuple(values)


def _function(table: dict[str, Any], key: str, where: str, folder: Path | None) -> str:
    """A ``module:function`` field, checked to name a module that can be found in ``folder``
    (None: the sealed kit, which carries no reference modules)."""
    spec = _need(table, key, str, where)
    if ":" not in spec:
        raise AssignmentError(f"{where}: {key} {spec!r} must look like 'module:function'")
    try:
        if folder is not None:
            locate(spec, folder)
    except ReferenceProblem as exc:
        raise AssignmentError(f"{where}: {key} {spec!r}: {exc}") from None
    return spec


def _points(table: dict[str, Any], where: str, default: float | None = None) -> float:
    """A table's ``points``: a finite number, not negative."""
    if "points" not in table and default is not None:
        return default
    value = _need(table, "points", (int, float), where)
    if not math.isfinite(value) or value < 0:
        raise AssignmentError(f"{where}: 'points' must be a finite number, 0 or more, not "
                              f"{value!r}")
    return float(value)


def _part(table: dict[str, Any], default_points: float, where: str, folder: Path | None,
          kinds: dict[str, Kind], takes: tuple[str, ...]) -> Part:
    """A part, from its own table (``takes``: the keys that table may have besides its
    kind's fields)."""
    kind_name = table.get("kind", "matrix")
    if not isinstance(kind_name, str):
        raise AssignmentError(f"{where}: 'kind' must be a name, one of {', '.join(kinds)}")
    if kind_name not in kinds:
        near = difflib.get_close_matches(str(kind_name), kinds, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise AssignmentError(f"{where}: kind {kind_name!r} is not one of "
                              f"{', '.join(kinds)}{hint}")
    kind = kinds[kind_name]
    for key in table:
        if key in takes or key in kind.fields:
            continue
        owners = [k.name for k in kinds.values() if key in k.fields]
        if owners:
            raise AssignmentError(f"{where}: '{key}' applies to kind "
                                  f"{' or '.join(map(repr, owners))} only")
        _known({key: None}, (*takes, *kind.fields), where)
    name = table.get("name", "answer")
    if not (isinstance(name, str) and name):
        raise AssignmentError(f"{where}: a part's 'name' must be a non-empty string")
    names = _names(table, "names", where)
    components = _names(table, "components", where)
    if len(components) == 1:
        raise AssignmentError(f"{where}: 'components' lists the numbers that together make "
                              "the answer, at least two; one is a name for 'names'")
    if not names and not components and not kind.textual:
        raise AssignmentError(f"{where}: 'names' must list at least one answer name")
    if components:
        names += (_joined(components),)
    try:
        options = kind.options(table, lambda key: _function(table, key, where, folder))
    except KindError as exc:
        raise AssignmentError(f"{where}: {exc}") from None
    return Part(
        name=name,
        kit=_kit(table, kind, options, where),
        title=str(table.get("title", "")),
        points=_points(table, where, default_points),
        reference=_function(table, "reference", where, folder)
        if kind.needs_reference or "reference" in table else "",
        kind=kind_name,
        names=names,
        answer_kind=kind,
        options=options,
        components=components,
        prose=_need(table, "prose", bool, where) if "prose" in table else False,
    )


def _kit(table: dict[str, Any], kind: Kind, options: dict[str, Any], where: str) -> str:
    """Whether the student kit's key holds the part (``"check"``) or leaves it to be judged
    at hand-in (``"hidden"``); by default its kind's choice (a number within a tolerance is
    hidden: its band's cells can be searched for)."""
    kit = table.get("kit", kind.kit_default(options))
    if kit not in ("check", "hidden"):
        raise AssignmentError(f"{where}: 'kit' must be \"check\" or \"hidden\", not {kit!r}")
    if kit == "hidden" and kind.symbolic:
        raise AssignmentError(f"{where}: kit = \"hidden\" is for answers that are not "
                              "symbolic (numbers, integers, tables); the key holds a symbolic "
                              "answer only as hashes at three points")
    if kit == "check" and not kind.sealable:
        raise AssignmentError(f"{where}: a {kind.name} part is judged at hand-in: the kit "
                              "cannot carry what judges it, so kit = \"check\" cannot hold")
    return kit


def _kinds(table: Any, where: str, folder: Path) -> dict[str, Kind]:
    """The built-in kinds and the ``[kinds]`` table's own: ``NAME = "file.py"`` (beside the
    toml) or ``"module"``, whose ``KIND`` is the kind."""
    if not isinstance(table, dict) or not all(isinstance(v, str) for v in table.values()):
        raise AssignmentError(f"{where}: [kinds] maps each kind's name to its module, such "
                              "as percent = \"percent_kind.py\"")
    found = dict(BUILTIN)
    for name, spec in table.items():
        if name in BUILTIN:
            raise AssignmentError(f"{where}: [kinds] {name} is a built-in kind already")
        try:
            module = load_module(spec, folder)
            found[name] = kind_of_module(module, name)
        except (ReferenceProblem, KindError) as exc:
            raise AssignmentError(f"{where}: [kinds] {name} = {spec!r}: {exc}") from None
    return found


def _mistakes(table: Any, where: str) -> dict[str, Mistake]:
    """The ``[mistakes.CODE]`` tables: each a sentence and how the code is recognised."""
    if not isinstance(table, dict):
        raise AssignmentError(f"{where}: [mistakes] must be a table")
    found = {}
    for code, raw in table.items():
        here = f"{where}: [mistakes.{code}]"
        if isinstance(raw, str):
            raise AssignmentError(f"{here} must be a table with 'text' and a 'switch' or a "
                                  "'relation', not a bare sentence")
        _known(raw, MISTAKE, here)
        text = _need(raw, "text", str, here)
        try:
            text.format(noun="answer")
        except (KeyError, IndexError, ValueError) as exc:
            raise AssignmentError(f"{here}: bad placeholder in 'text' ({exc}); use {{noun}} "
                                  "for the answer's kind (\"matrix\", \"value\"...), and "
                                  "{{ }} for a brace") from None
        switch, relation = raw.get("switch"), raw.get("relation")
        if relation is not None and not isinstance(relation, str):
            raise AssignmentError(f"{here}: 'relation' must be one name, one of "
                                  f"{', '.join(RELATIONS)}")
        if switch is None and relation is None:
            raise AssignmentError(f"{here}: say how it is recognised: 'switch' (a keyword "
                                  "of the reference functions) or 'relation' (one of "
                                  f"{', '.join(RELATIONS)})")
        if switch is not None and not (isinstance(switch, str) and switch.isidentifier()):
            raise AssignmentError(f"{here}: 'switch' must be a Python keyword name")
        if relation is not None and relation not in RELATIONS:
            near = difflib.get_close_matches(str(relation), RELATIONS, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise AssignmentError(f"{here}: relation {relation!r} is not one of "
                                  f"{', '.join(RELATIONS)}{hint}")
        found[code] = Mistake(code, text, switch, relation)
    for relation in RELATIONS:
        codes = [m.code for m in found.values() if m.relation == relation]
        if len(codes) > 1:
            raise AssignmentError(f"{where}: [mistakes] {' and '.join(codes)} both declare "
                                  f"relation {relation!r}; one code per relation")
    return found


def _specialisations(items: list[str], where: str) -> tuple[tuple[str, str], ...]:
    found = []
    for item in items:
        symbol, sep, value = item.partition("=")
        if not sep or not symbol.strip() or not value.strip():
            raise AssignmentError(f"{where}: specialisation {item!r} must look like 'symbol=value'")
        found.append((symbol.strip(), value.strip()))
    return tuple(found)


def _chain(table: dict[str, Any], where: str) -> Chain:
    """A ``[[chain]]`` table: its instances, and steps whose names and sentence may hold
    ``{instance}`` and ``{n}`` (1-based), expanded once per instance."""
    chain_id = _need(_known(table, CHAIN, where), "id", str, where)
    where = f"chain {chain_id}"
    instances = _names(table, "instances", where) or ("",)
    steps = []
    for i, raw in enumerate(table.get("step", [])):
        here = f"{where} step {i + 1}"
        _known(raw, STEP, here)
        key = _need(raw, "id", str, here)
        what = _need(raw, "what", str, here)
        names = _names(raw, "names", here)
        shared = not raw.get("per_instance", True)
        for n, instance in enumerate(instances[:1] if shared else instances):
            fill = {"instance": instance, "n": n + 1}
            try:
                steps.append(Step(key, None if shared or not instance else instance,
                                  what.format(**fill), tuple(x.format(**fill) for x in names),
                                  bool(raw.get("transpose", False)), n,
                                  bool(raw.get("defines", False))))
            except (KeyError, IndexError, ValueError) as exc:
                raise AssignmentError(f"{here}: bad placeholder in a name or 'what' ({exc}); "
                                      "use {instance} and {n}") from None
    if not steps:
        raise AssignmentError(f"{where}: no [[chain.step]] tables")
    return Chain(chain_id, tuple(steps),
                 str(table.get("end", "{answer} does not follow from them")))


def _suffixed(chain: Chain, suffix: str) -> Chain:
    """``chain`` with each step's names tried with ``suffix`` first (``KjQ4`` beside ``Kj``)."""
    if not suffix:
        return chain
    steps = tuple(Step(s.key, s.instance, s.what, tuple(n + suffix for n in s.names) + s.names,
                       s.transpose, s.index, s.defines) for s in chain.steps)
    return Chain(chain.id, steps, chain.end)


def _question(table: dict[str, Any], index: int, mistakes: dict[str, Mistake],
              chains: dict[str, Chain], folder: Path | None, kinds: dict[str, Kind]
              ) -> Question:
    where = f"question {index + 1}"
    fields = {f for kind in kinds.values() for f in kind.fields}
    _known(table, (*QUESTION, *fields), where)
    qid = _need(table, "id", str, where)
    where = f"question {qid}"
    points = _points(table, where)
    raw_parts = table.get("part")
    if raw_parts is None:
        parts = (_part(table, points, where, folder, kinds, QUESTION),)
    else:
        if not isinstance(raw_parts, list) or not raw_parts:
            raise AssignmentError(f"{where}: 'part' must be [[question.part]] tables")
        misplaced = sorted(fields & set(table))
        if misplaced:
            raise AssignmentError(f"{where}: {', '.join(misplaced)} belong in its "
                                  "[[question.part]] tables, which each have a kind")
        if not all(isinstance(p, dict) for p in raw_parts):
            raise AssignmentError(f"{where}: 'part' must be [[question.part]] tables")
        parts = tuple(_part(p, 0, f"{where} part {i + 1}", folder, kinds, PART)
                      for i, p in enumerate(raw_parts))
        names = [p.name for p in parts]
        if len(set(names)) != len(names):
            raise AssignmentError(f"{where}: its parts' names repeat: {names}")
        total = sum(p.points for p in parts)
        if abs(total - points) > 1e-9:
            raise AssignmentError(f"{where}: its parts' points add up to {total}, not {points}")
    partial = table.get("partial", {})
    if not isinstance(partial, dict):
        raise AssignmentError(f"{where}: 'partial' must be a table of mistake codes and "
                              "fractions, such as {{ scaled = 0.25 }}")
    for code, fraction in partial.items():
        if code not in mistakes:
            raise AssignmentError(f"{where}: partial credit names unknown mistake code {code!r}")
        if not isinstance(fraction, (int, float)) or not 0 <= fraction <= 1:
            raise AssignmentError(f"{where}: partial credit for {code!r} must be between 0 and 1")
    chain = None
    if "chain" in table:
        name = _need(table, "chain", str, where)
        if name not in chains:
            raise AssignmentError(f"{where}: chain {name!r} is not one of the [[chain]] tables "
                                  f"({', '.join(sorted(chains)) or 'none'})")
        chain = _suffixed(chains[name], str(table.get("step_suffix", "")))
    return Question(
        id=qid,
        title=_need(table, "title", str, where),
        points=points,
        parts=parts,
        file_hints=_names(table, "file_hints", where),
        specialisations=_specialisations(table.get("specialisations", []), where),
        partial={code: float(f) for code, f in partial.items()},
        chain=chain,
        output_hints=_names(table, "output_hints", where),
        bonus=_need(table, "bonus", bool, where) if "bonus" in table else False,
        headings=_names(table, "headings", where),
    )


def _late(table: Any, where: str) -> LatePolicy:
    """The optional ``[late]`` table: due (a TOML date-time with its offset), per_day,
    flagged and max, each fraction between 0 and 1."""
    if not isinstance(table, dict):
        raise AssignmentError(f"{where}: [late] must be a table")
    unknown = sorted(set(table) - {"due", "per_day", "flagged", "max"})
    if unknown:
        raise AssignmentError(f"{where}: [late] has unknown keys {', '.join(unknown)} (it "
                              "takes due, per_day, flagged and max)")
    due = table.get("due")
    if due is not None and not (isinstance(due, datetime) and due.tzinfo is not None):
        raise AssignmentError(f"{where}: [late] due must be a date-time with its time zone, "
                              "such as 2026-10-02T23:59:00-07:00")
    fractions = {}
    for key in ("per_day", "flagged", "max"):
        value = table.get(key, 1.0 if key == "max" else 0.0)
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not 0 <= value <= 1:
            raise AssignmentError(f"{where}: [late] {key} must be a fraction between 0 and 1, "
                                  f"not {value!r}")
        fractions[key] = float(value)
    if fractions["per_day"] and due is None:
        raise AssignmentError(f"{where}: [late] per_day needs the due date-time ('due')")
    return LatePolicy(due, fractions["per_day"], fractions["flagged"], fractions["max"])


REQUIREMENT = re.compile(r"[A-Za-z0-9](?:[A-Za-z0-9._-]{0,99})(?:\[[A-Za-z0-9,._ -]{1,200}\])?"
                         r"(?:\s*(?:[<>=!~]=?|===)\s*[A-Za-z0-9.*+!_-]{1,60}"
                         r"(?:\s*,\s*(?:[<>=!~]=?|===)\s*[A-Za-z0-9.*+!_-]{1,60}){0,5})?")
"""A pip requirement as the toml may name one: a name, extras, and version bounds (no URLs,
no options: a requirement is installed by name, from the index)."""


def _package(item: Any, where: str) -> Package:
    """One of [environment]'s ``packages``: ``"numpy"`` (installed and imported by that name)
    or ``{ pip = "pyyaml", module = "yaml" }``."""
    if isinstance(item, dict):
        _known(item, ("pip", "module"), where)
        requirement, module = item.get("pip"), item.get("module")
    else:
        requirement, module = item, None
    if not (isinstance(requirement, str) and REQUIREMENT.fullmatch(requirement.strip())):
        raise AssignmentError(f"{where}: {requirement!r} is no pip requirement (a name such as "
                              "\"numpy\", with version bounds if needed: \"numpy>=1.26\")")
    name = re.match(r"[A-Za-z0-9._-]+", requirement.strip()).group()
    module = module if module is not None else name.replace("-", "_")
    if not (isinstance(module, str) and module.isidentifier()):
        raise AssignmentError(f"{where}: the module of {requirement!r} must be the name it is "
                              f"imported by, not {module!r}")
    return Package(requirement.strip(), module)


def _environment(table: Any, path: Path, sealed: bool) -> Environment:
    """The ``[environment]`` table: ``packages`` student code may import, and the course's
    ``files`` beside the toml."""
    where = f"{path}: [environment]"
    _known(table, ("packages", "files"), where)
    raw = table.get("packages", [])
    if not isinstance(raw, list):
        raise AssignmentError(f"{where}: 'packages' must be a list, such as [\"numpy\", "
                              "\"matplotlib\"]")
    packages = tuple(_package(item, where) for item in raw)
    files = _names(table, "files", where)
    folder = Path(path).parent.resolve()
    for file in files:
        resolved = (folder / file).resolve()
        if not resolved.is_relative_to(folder) or file.startswith(("/", "\\")):
            raise AssignmentError(f"{where}: the course file {file!r} must be a path beside "
                                  "the assignment.toml")
        if not sealed and not resolved.is_file():
            raise AssignmentError(f"{where}: there is no course file {file!r} beside "
                                  f"{path}")
    return Environment(packages, files)


def _number(text: str) -> float:
    """The value of a bound as the toml writes it: numbers and pi, with + - * / and
    brackets (read by walking its syntax tree, never evaluated as code)."""
    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return value(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and \
                not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            return -value(node.operand) if isinstance(node.op, ast.USub) else value(node.operand)
        if isinstance(node, ast.BinOp) and type(node.op) in OPERATIONS:
            return OPERATIONS[type(node.op)](value(node.left), value(node.right))
        raise ValueError(text)

    return value(ast.parse(text, mode="eval"))


OPERATIONS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
              ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b}


def _symbols(table: Any, path: Path) -> dict[str, SymbolDomain]:
    """The ``[symbols]`` table: each symbol's domain, ``{ min = ..., max = ..., positive =
    true }`` (any of them)."""
    where = f"{path}: [symbols]"
    if not isinstance(table, dict):
        raise AssignmentError(f"{where} must be a table of symbols")
    found = {}
    for name, raw in table.items():
        here = f"{where} {name}"
        if not name.isidentifier():
            raise AssignmentError(f"{here}: a symbol's name must be a Python name")
        _known(raw, ("min", "max", "positive"), here)
        bounds = {}
        for key in ("min", "max"):
            text = raw.get(key)
            if text is None:
                continue
            text = str(text) if isinstance(text, (int, float)) and not isinstance(text, bool) \
                else text
            try:
                bounds[key] = (text, _number(text)) if isinstance(text, str) and \
                    len(text) < 100 else None
            except (ValueError, SyntaxError, ZeroDivisionError):
                bounds[key] = None
            if bounds[key] is None or not math.isfinite(bounds[key][1]):
                raise AssignmentError(f"{here}: {key} must be a number, or one written with "
                                      f"pi and + - * / (such as \"-pi/2\"), not {text!r}")
        if "min" in bounds and "max" in bounds and not bounds["min"][1] < bounds["max"][1]:
            raise AssignmentError(f"{here}: min must be less than max")
        positive = raw.get("positive", False)
        if not isinstance(positive, bool):
            raise AssignmentError(f"{here}: positive must be true or false")
        found[name] = SymbolDomain(bounds.get("min", (None,))[0], bounds.get("max", (None,))[0],
                                   positive)
    return found


def _limit(meta: dict[str, Any], key: str, default: float, most: float, path: Path, *,
           least: float = 1) -> float:
    """One of [assignment]'s limits: a number from ``least`` to ``most``."""
    value = meta.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not least <= value <= most:
        raise AssignmentError(f"{path}: [assignment] {key} must be a number from {least:g} "
                              f"to {most:g}, not {value!r}")
    return float(value)


def load_assignment(path: Path | None = None, *, sealed: bool = False) -> Assignment:
    """Read ``path`` (the bundled default assignment when None), raising
    :class:`AssignmentError`.  A ``sealed`` assignment (the student kit's) has no reference
    modules beside it, so its ``reference`` and ``checker`` fields are not looked up."""
    path = path or default_assignment_path()
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise AssignmentError(f"cannot read {path}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise AssignmentError(f"{path} is not valid TOML: {exc}") from None
    _known(data, TOP, str(path))
    meta = _known(data.get("assignment", {}), META, f"{path}: [assignment]")
    mistakes = _mistakes(data.get("mistakes", {}), str(path))
    raw_aliases = data.get("aliases", {})
    if not isinstance(raw_aliases, dict) or not all(
            isinstance(v, list) and all(isinstance(n, str) and n for n in v)
            for v in raw_aliases.values()):
        raise AssignmentError(f"{path}: [aliases] maps each symbol to a list of the names "
                              "students may give it")
    aliases = {k: tuple(v) for k, v in raw_aliases.items()}
    for symbol, names in aliases.items():
        if symbol not in names:
            raise AssignmentError(f"{path}: aliases of {symbol!r} must include {symbol!r} itself")
    raw_questions = data.get("question", [])
    if not raw_questions:
        raise AssignmentError(f"{path}: no [[question]] tables")
    chains = {c.id: c for c in (_chain(t, f"chain {i + 1}")
                                for i, t in enumerate(data.get("chain", [])))}
    kinds = _kinds(data.get("kinds", {}), str(path), Path(path).parent)
    questions = tuple(_question(q, i, mistakes, chains, None if sealed else Path(path).parent,
                                kinds)
                      for i, q in enumerate(raw_questions))
    ids = [q.id for q in questions]
    if len(set(ids)) != len(ids):
        raise AssignmentError(f"{path}: question ids repeat: {ids}")
    spelt = [s.lower() for q in questions for s in (q.id, *q.headings)]
    if len(set(spelt)) != len(spelt):
        twice = sorted({s for s in spelt if spelt.count(s) > 1})
        raise AssignmentError(f"{path}: {', '.join(twice)} would name two questions: a "
                              "question's headings may not repeat an id or another heading")
    step_names = _step_names(questions)
    for q in questions:
        for part in q.parts:
            clash = sorted(step_names.keys() & set(part.names))
            if clash:
                raise AssignmentError(f"question {q.id}: {', '.join(clash)} name a step of a "
                                      "chain, and a step is never an answer")
    environment = _environment(data.get("environment", {}), Path(path), sealed)
    limits = Limits(
        time_s=_limit(meta, "time_limit", 60, 3600, path),
        memory_mb=int(_limit(meta, "memory_limit_mb", 2048, 1 << 20, path, least=64)),
        output_kb=int(_limit(meta, "output_limit_kb", 1024, 1 << 20, path)),
        notebook_s=_limit(meta, "notebook_time_limit", 300, 6 * 3600, path),
        packages=tuple(p.module for p in environment.packages),
        answer_names=tuple(sorted({squashed(n) for q in questions for part in q.parts
                                   for n in (*part.names, *part.components)})),
    )
    reveal = meta.get("reveal", False)
    if not isinstance(reveal, bool):
        raise AssignmentError(f"{path}: [assignment] reveal must be true or false, not "
                              f"{reveal!r}")
    pending = meta.get("needs_review_points", "zero")
    if not (isinstance(pending, str) and pending in NEEDS_REVIEW_POINTS):
        raise AssignmentError(f"{path}: [assignment] needs_review_points must be "
                              f"{' or '.join(map(repr, NEEDS_REVIEW_POINTS))} (the points "
                              "Gradescope gives a question that waits for a person), not "
                              f"{pending!r}")
    return Assignment(
        id=str(meta.get("id", Path(path).parent.name)),
        title=str(meta.get("title", "")),
        limits=limits,
        reveal=reveal,
        aliases=aliases,
        mistakes=mistakes,
        questions=questions,
        source=Path(path),
        late=_late(data.get("late", {}), str(path)),
        needs_review_points=pending,
        kinds=dict(data.get("kinds", {})),
        environment=environment,
        symbols=_symbols(data.get("symbols", {}), Path(path)),
    )
