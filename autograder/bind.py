"""Stage 2, bind: decide which captured value answers which question.

In order of trust: a value whose *name* is one the assignment lists for the question
(``Kbtotal``, ``Kb_total``, ...), preferring files whose name points at that question
(``Kb_soft.py`` → Q2); then, for questions still unanswered, a value whose *content* is the
right answer or one of its known mistakes.  A value answers one question at most, and every
answer records where it came from.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import PurePosixPath

from autograder.assignment import Assignment, Part, Question
from autograder.expected import Expected
from autograder.judge import EXPECTED_WORDS, coerce, judge_part, shape_words
from autograder.run import Capture, Value


@dataclass(frozen=True)
class Source:
    file: str
    name: str | None
    cell: int | None


@dataclass(frozen=True)
class Answer:
    qid: str
    part: str
    value: object
    source: Source
    how: str  # "name" | "content"


@dataclass(frozen=True)
class Answers:
    submission: str
    bound: dict[tuple[str, str], Answer]
    capture: Capture

    def get(self, qid: str, part: str) -> Answer | None:
        return self.bound.get((qid, part))


def _squash(name: str) -> str:
    return re.sub(r"[_\W]", "", name).lower()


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


def _name_rank(part: Part, name: str) -> int | None:
    if name in part.names:
        return part.names.index(name)
    squashed = {_squash(n): i for i, n in enumerate(part.names)}
    if _squash(name) in squashed:
        return len(part.names) + squashed[_squash(name)]
    return None


def _claimed(name: str, questions: frozenset[str] | set[str], assignment: Assignment) -> bool:
    """Whether one of ``questions`` accepts ``name`` as an answer name."""
    return any(_name_rank(part, name) is not None
               for q in assignment.questions if q.id in questions for part in q.parts)


def _order_key(value: Value) -> tuple:
    return (value.cell is None, value.cell or 0)


def bind(capture: Capture, assignment: Assignment, expected: Expected) -> Answers:
    """Bind answers by name, then by content, one value per question part."""
    values = capture.values
    offers = []
    for question in assignment.questions:
        for part in question.parts:
            for index, value in enumerate(values):
                rank = _name_rank(part, value.name)
                if rank is None or coerce(part.kind, value.value) is None:
                    continue
                points_at = ({value.section} if value.section
                             else file_questions(value.file, assignment))
                fit = 0 if question.id in points_at else 1 if not points_at else 2
                if fit == 2 and _claimed(value.name, points_at, assignment):
                    continue  # Kbtotal in a Q1 file is Q1's, even though Q2 accepts the name
                # a later value of the same name (re-assigned, later cell) beats an earlier one
                offers.append(((fit, rank, -index), question, part, index))
    bound: dict[tuple[str, str], Answer] = {}
    used: set[int] = set()
    for _, question, part, index in sorted(offers, key=lambda o: o[0]):
        key = (question.id, part.name)
        if key in bound or index in used:
            continue
        bound[key] = _answer(question, part, values[index], "name")
        used.add(index)
    for question in assignment.questions:
        for part in question.parts:
            key = (question.id, part.name)
            if key in bound:
                continue
            found = _by_content(question, part, values, used, assignment, expected)
            if found is not None:
                bound[key] = _answer(question, part, values[found], "content")
                used.add(found)
    return Answers(capture.submission, bound, capture)


def _described(value: object) -> str:
    return f"the text {value[:40]!r}" if isinstance(value, str) else shape_words(value)


def unusable(capture: Capture, part: Part) -> tuple[str, ...]:
    """Why the value named most like ``part``'s answer was not used, for a part left without
    one: the sandbox refused it (too large, not maths, containing itself), or it is not the
    kind of value the part asks for."""
    notes = [(_name_rank(part, r.name), f"{r.name} in {r.file}, but it could not be read "
                                         f"({r.reason})")
             for r in capture.refused if _name_rank(part, r.name) is not None]
    notes += [(_name_rank(part, v.name), f"{v.name} in {v.file}, but it is "
                                         f"{_described(v.value)}, not "
                                         f"{EXPECTED_WORDS.get(part.kind, part.kind)}")
              for v in capture.values
              if _name_rank(part, v.name) is not None and coerce(part.kind, v.value) is None]
    return tuple(note for _, note in sorted(notes, key=lambda n: n[0])[:1])


def _answer(question: Question, part: Part, value: Value, how: str) -> Answer:
    return Answer(question.id, part.name, value.value,
                  Source(value.file, value.name, value.cell), how)


def _by_content(question: Question, part: Part, values: list[Value], used: set[int],
                assignment: Assignment, expected: Expected) -> int | None:
    """The index of an unused value that is this part's answer or a known mistake of it.

    Only matrices are matched by content: a scalar answer such as Q4r's ``w`` is also the
    symbol every submission defines, so scalars must be named to count.  A value that only
    resembles a known mistake is taken only from a file whose name points at the question:
    a left-finger intermediate of Q1 is not an attempt at Q2.
    """
    if part.kind != "matrix":
        return None
    fallback = None
    for index in sorted(range(len(values)), key=lambda i: _order_key(values[i]), reverse=True):
        value = values[index]
        if index in used or coerce(part.kind, value.value) is None:
            continue
        verdict = judge_part(value.value, question, part, assignment, expected)
        if verdict.status == "correct":
            return index
        if (verdict.mistakes and fallback is None and "numeric-values" not in verdict.mistakes
                and question.id in file_questions(value.file, assignment)):
            fallback = index
    return fallback
