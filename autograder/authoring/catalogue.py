"""The reference answers and the mistake catalog, computed once and cached on disk.

The catalog is *generated*: every question's reference function is run again with each of the
assignment's mistake switches it takes (and each pair of them) turned on, and a result made of
several terms gives each term alone (the ``one-term`` relation); every result that differs
from the right answer is kept with the codes that produced it.  A wrong student answer equal
to a catalog entry is named by that entry's codes.

What a reference function returns is the answer itself, or an object with ``answer`` and,
optionally, ``terms`` (the summands of the answer) and ``steps()`` (its intermediates by step
id, one value per instance).  A mistake's switch is passed as a keyword, ``switch=True``, to
the functions whose signature names it (or takes ``**switches``).

The cache is keyed by :func:`~autograder.authoring.cachekey.cache_key` (the package version
and a hash of the reference modules' sources, this module, the codec and the assignment
file), so it is recomputed only when one of them changes.
"""

from __future__ import annotations

import inspect
import json
from dataclasses import dataclass
from functools import cached_property
from itertools import combinations
from pathlib import Path
from typing import Any

import sympy as sp

from autograder.authoring.assignment import Assignment, AssignmentError, Mistake, Part
from autograder.authoring.cachekey import cache_key, cache_path
from autograder.authoring.masters import course_text
from autograder.authoring.references import ReferenceProblem, resolve
from autograder.judging.compare import domains_of
from autograder.judging.kinds import Context, coerce, shape_words
from autograder.sandbox.inside import codec
from autograder.storage import write_atomically


@dataclass(frozen=True)
class CatalogEntry:
    """A known wrong answer: the reference with these mistakes in it."""

    codes: tuple[str, ...]
    value: Any


def part_key(qid: str, part: str) -> str:
    return f"{qid}/{part}"


def _value(result: Any) -> Any:
    """A reference function's answer: its ``answer``, or the value itself."""
    return getattr(result, "answer", result)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, sp.MatrixBase) and isinstance(b, sp.MatrixBase):
        return a.shape == b.shape and all(sp.cancel(x - y) == 0 for x, y in zip(a, b))
    if isinstance(a, sp.MatrixBase) or isinstance(b, sp.MatrixBase):
        return False
    return sp.simplify(sp.sympify(a) - sp.sympify(b)) == 0


def _terms(result: Any) -> tuple[Any, ...]:
    return tuple(getattr(result, "terms", ()))


def reference_steps(result: Any) -> dict[str, list[Any]]:
    """The intermediates a reference result keeps, by step key, one value per instance: what
    its ``steps()`` returns, or nothing for a result without steps."""
    steps = getattr(result, "steps", None)
    return {key: list(values) for key, values in steps().items()} if callable(steps) else {}


def takes(compute: Any, switch: str) -> bool:
    """Whether a reference function accepts ``switch`` as a keyword."""
    parameters = inspect.signature(compute).parameters.values()
    return any(p.name == switch and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
               or p.kind == p.VAR_KEYWORD for p in parameters)


def _run(compute: Any, switches: tuple[Mistake, ...]) -> Any:
    """``compute`` with ``switches`` on; a ValueError is the mistake's own failure (a singular
    matrix), anything else a problem of the reference, naming the switches."""
    try:
        return compute(**{m.switch: True for m in switches})
    except ValueError:
        raise
    except Exception as exc:
        on = " with " + ", ".join(f"{m.switch}=True" for m in switches) if switches else ""
        raise ReferenceProblem(f"computing it{on} failed ({type(exc).__name__}: {exc})") \
            from None


@dataclass
class Generated:
    """What the reference computes for one part: the right answer, the catalog, the codes
    whose computation fails (with why), the intermediates, and the codes that took effect."""

    right: Any
    catalog: list[CatalogEntry]
    failures: dict[str, str]
    steps: dict[str, list]
    effective: set[str]


def generate(part: Part, folder: Path, mistakes: dict[str, Mistake]) -> Generated:
    """Everything the reference computes for ``part`` (whose assignment.toml is in
    ``folder``), under the assignment's ``mistakes``; for a part of a kind that needs no
    reference (a written answer), its title stands for the answer."""
    if not part.reference:
        return Generated(part.title or part.name, [], {}, {}, set())
    compute = resolve(part.reference, folder)
    try:
        result = _run(compute, ())
    except ValueError as exc:
        raise ReferenceProblem(f"computing it failed (ValueError: {exc})") from None
    right = _value(result)
    done = Generated(right, [], {}, reference_steps(result), set())

    def keep(codes: tuple[str, ...], value: Any) -> None:
        if not (_same(value, right) or any(_same(value, e.value) for e in done.catalog)):
            done.catalog.append(CatalogEntry(codes, value))

    one_term = next((m for m in mistakes.values() if m.relation == "one-term"), None)
    if one_term and len(_terms(result)) > 1:
        done.effective.add(one_term.code)
        for term in _terms(result):
            keep((one_term.code,), term)
    switched = []
    for mistake in (m for m in mistakes.values() if m.switch and takes(compute, m.switch)):
        try:
            value = _value(_run(compute, (mistake,)))
        except ValueError as exc:
            done.failures[mistake.code] = str(exc)
            done.effective.add(mistake.code)
            continue
        if not _same(value, right):
            keep((mistake.code,), value)
            switched.append(mistake)
            done.effective.add(mistake.code)
    for first, second in combinations(switched, 2):
        try:
            value = _value(_run(compute, (first, second)))
        except ValueError:
            continue
        keep((first.code, second.code), value)
    return done


class Catalogue:
    """Reference answers, intermediate steps and the mistake catalog of one assignment, as
    the cache holds them; catalog trees decode on first use."""

    def __init__(self, answers: dict[str, Any], catalog_trees: dict[str, list[dict]],
                 failures: dict[str, dict[str, str]],
                 step_trees: dict[str, dict[str, list[dict]]] | None = None,
                 warnings: tuple[str, ...] = (), assignment: Assignment | None = None,
                 course_text: tuple[str, ...] = ()) -> None:
        self.answers = answers
        self.course_text = frozenset(course_text)  # the handout's prose, in normal form
        self._catalog_trees = catalog_trees
        self.failures = failures
        self._step_trees = step_trees or {}
        self.warnings = warnings  # for the instructor: mistakes that can never be detected
        self._assignment = assignment
        self._catalog: dict[str, list[CatalogEntry]] = {}
        self._steps: dict[tuple[str, str, int], Any] = {}
        self._functions: dict[tuple[str, str], Any] = {}

    def function(self, qid: str, part: str, field: str) -> Any:
        """The function a part's field names (a checked part's ``checker``), loaded on first
        use."""
        key = (part_key(qid, part), field)
        if key not in self._functions:
            spec = self._assignment.question(qid).part(part).options[field]
            self._functions[key] = resolve(spec, self._assignment.source.parent)
        return self._functions[key]

    def load_functions(self) -> None:
        """Import every function the parts name, now: the reference's modules (numpy, scipy)
        take seconds to import, which no question's budget must be charged for."""
        for question in self._assignment.questions if self._assignment else ():
            for part in question.parts:
                for field in part.answer_kind.functions:
                    self.function(question.id, part.name, field)

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_functions": {}}  # loaded functions stay in their process

    def step(self, qid: str, part: str, key: str, index: int) -> Any:
        """The reference value of one intermediate step, or None if the reference has none."""
        slot = (part_key(qid, part), key, index)
        if slot not in self._steps:
            trees = self._step_trees.get(slot[0], {}).get(key, [])
            self._steps[slot] = codec.decode(trees[index]) if index < len(trees) else None
        return self._steps[slot]

    def step_counts(self, qid: str, part: str) -> dict[str, int]:
        """How many values the reference keeps of each of ``part``'s steps, by step key."""
        return {key: len(trees) for key, trees in self._step_trees.get(part_key(qid, part),
                                                                        {}).items()}

    def answer(self, qid: str, part: str) -> Any:
        return self.answers[part_key(qid, part)]

    def catalog(self, qid: str, part: str) -> list[CatalogEntry]:
        key = part_key(qid, part)
        if key not in self._catalog:
            self._catalog[key] = [
                CatalogEntry(tuple(e["codes"]), codec.decode(e["tree"]))
                for e in self._catalog_trees.get(key, [])
            ]
        return self._catalog[key]

    @cached_property
    def symbols(self) -> frozenset[str]:
        """Names of every symbol the reference answers use."""
        return frozenset(s.name for value in self.answers.values() for s in _symbols_of(value))


def _symbols_of(value: Any) -> set[sp.Symbol]:
    """The symbols of a reference answer: an expression, a matrix, a (nested) list of them,
    or a written part's text (none)."""
    if isinstance(value, (list, tuple)):
        return set().union(*(_symbols_of(v) for v in value))
    return set(getattr(value, "free_symbols", ()))


def build_cache(assignment: Assignment) -> dict:
    """Compute every answer and catalog of ``assignment`` as the cache's JSON document."""
    answers, catalogs, failures, steps = {}, {}, {}, {}
    effective: set[str] = set()
    folder = assignment.source.parent
    for question in assignment.questions:
        computed = {}
        for part in question.parts:
            try:
                computed[part.name] = generate(part, folder, assignment.mistakes)
            except ReferenceProblem as exc:
                raise _problem(assignment, question, part, exc) from None
        rights = {part.name: coerce(part, codec.decode(codec.encode(computed[part.name].right)))
                  for part in question.parts}  # as the judge will see them
        for part in question.parts:
            done = computed[part.name]
            try:
                _check_answer(part, done.right, rights, folder, assignment)
            except ReferenceProblem as exc:
                raise _problem(assignment, question, part, exc) from None
            key = part_key(question.id, part.name)
            answers[key] = codec.encode(done.right)
            catalogs[key] = [{"codes": list(e.codes), "tree": codec.encode(e.value)}
                             for e in done.catalog]
            failures[key] = done.failures
            steps[key] = {step: [codec.encode(v) for v in values]
                          for step, values in done.steps.items()}
            effective |= done.effective
    return {"key": cache_key(assignment), "answers": answers, "catalog": catalogs,
            "failures": failures, "steps": steps,
            "warnings": undetectable(assignment, effective),
            "course_text": course_text(assignment)}


def _problem(assignment: Assignment, question: Any, part: Part,
             exc: ReferenceProblem) -> AssignmentError:
    where = f"question {question.id}" + (f" part {part.name}" if len(question.parts) > 1
                                         else "")
    return AssignmentError(f"{assignment.source}: {where}: reference {part.reference!r}: "
                           f"{exc}")


def _check_answer(part: Part, right: Any, rights: dict[str, Any], folder: Path,
                  assignment: Assignment) -> None:
    """The reference answer must be of the part's own kind (and pass what the kind asks of
    its example, such as a checked part's checker, told the other parts' reference
    answers), or no student answer could ever be right."""
    got = rights[part.name]
    if got is None:
        raise ReferenceProblem(f"its answer is {shape_words(right)}, not of kind {part.kind!r}")
    context = Context(lambda field: resolve(part.options[field], folder),
                      {n: v for n, v in rights.items() if n != part.name and v is not None},
                      domains_of(assignment.symbols))
    try:
        problem = part.answer_kind.check_example(got, part, context)
    except ReferenceProblem:
        raise
    except Exception as exc:  # the instructor's checker: say how it failed
        spec = next((part.options[f] for f in part.answer_kind.functions), "")
        raise ReferenceProblem(f"the checker {spec!r} failed on its example answer "
                               f"({type(exc).__name__}: {exc})") from None
    if problem:
        raise ReferenceProblem(problem)


def undetectable(assignment: Assignment, effective: set[str]) -> list[str]:
    """A sentence for each switch-only mistake that no reference computation shows."""
    return [f"mistake {m.code!r} can never be detected: no reference function takes the "
            f"switch {m.switch!r}, or turning it on changes no answer"
            for m in assignment.mistakes.values()
            if m.switch and not m.relation and m.code not in effective]


def load_catalogue(assignment: Assignment, directory: Path | None = None) -> Catalogue:
    """The cached answers of ``assignment``, rebuilt first if the cache is missing or stale."""
    path, key = cache_path(assignment, directory)
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
        if document.get("key") != key:
            raise ValueError("stale")
    except (OSError, ValueError):
        document = build_cache(assignment)
        try:
            write_atomically(path, json.dumps(document))
        except OSError:
            pass  # a read-only cache location only costs the recomputation next time
    answers = {k: codec.decode(tree) for k, tree in document["answers"].items()}
    return Catalogue(answers, document["catalog"], document["failures"],
                    document.get("steps", {}), tuple(document.get("warnings", ())), assignment,
                    tuple(document.get("course_text", ())))
