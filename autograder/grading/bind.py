"""Stage 2 of grading, bind: decide which captured value answers which question, all at once.

Every value a submission left is a *candidate* (a name reassigned in a later cell or
statement gives one candidate per value).  Binding weighs, for every question at once, what
is known of each candidate: its name (``Kbtotal``, ``Kb_total``, ...), the file or notebook
section it came from (``Kb_soft.py`` → Q2), how recent it is, and — from the table of
verdicts (:class:`autograder.judging.judge.Judgements`) — whether it *is* a question's right answer:

1. a value exactly right for a question answers it (named values first), so a ``Kbtotal``
   that computes the soft-finger stiffness answers the soft-finger question, and the report
   says so;
2. the remaining questions take the values named for them, files pointing at them first,
   later values before earlier ones (an earlier value of a name counts only when its later
   value went to another question);
3. a question still unanswered takes a value that is one of its known mistakes, from a file
   whose name points at it;
4. a number still unanswered takes a right value under a name of the student's own from a
   file or section that points at its question, for a person to decide (numbers are never
   credited by their value alone).

Values named like an intermediate step of a chain (``Kb1``, ``Jq2``) and symbols named like an
answer (the spring constant ``kb``, not the matrix ``Kb``) are never answers.  A question
answered only by an unnamed value, among many unnamed variants of it, is not credited: that is
guessing, and a person decides.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from difflib import SequenceMatcher

import sympy as sp

from autograder.authoring.assignment import (Assignment, Part, Question, file_questions,
                                             squashed)
from autograder.judging.chain import agreement
from autograder.judging.judge import Judgements, Verdict
from autograder.judging.kinds import shape_words
from autograder.sandbox import Capture, Text, Value
from autograder.sandbox import students_own

GUESS_LIMIT = 3
"""Unnamed variants of one answer (itself, negated, scaled, transposed, a few entries off)
beyond which a value found by content is not credited but sent to a person; and the earlier
values of a name under one heading beyond which they are a search, not an answer given
before an exploration."""
OWN_LIMIT = 12
"""Numbers under names of the student's own, standing where a question's number was looked
for, beyond which the person deciding on one of them is told how many stood there (a course
script's part has a few: a count, an angle, a force)."""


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
    how: str  # "name" | "content" | "own name" (a right number under a name of the student's)
    key: int = -1  # the candidate's index in the capture's values
    guesses: int = 0  # found by content among this many unnamed variants (0: not counted);
    # for an own name, among this many numbers under names of the student's own
    earlier_right: bool = False  # an earlier value of its name, under its heading, is right


@dataclass(frozen=True)
class Answers:
    submission: str
    bound: dict[tuple[str, str], Answer]
    capture: Capture
    notes: dict[str, tuple[str, ...]] = field(default_factory=dict)  # per question id
    unused: dict[tuple[str, str], tuple[str, ...]] = field(default_factory=dict)
    """For each part left without an answer: why the value named most like it was not used."""

    def get(self, qid: str, part: str) -> Answer | None:
        return self.bound.get((qid, part))


def _name_rank(part: Part, name: str) -> int | None:
    if name in part.names:
        return part.names.index(name)
    alike = {squashed(n): i for i, n in enumerate(part.names)}
    if squashed(name) in alike:
        return len(part.names) + alike[squashed(name)]
    return None


def _claimed(name: str, questions: frozenset[str] | set[str] | None,
             assignment: Assignment) -> bool:
    """Whether one of ``questions`` (any question, with None) accepts ``name`` as an answer
    name."""
    return any(_name_rank(part, name) is not None for q in assignment.questions
               if questions is None or q.id in questions for part in q.parts)


def _is_symbol_definition(value: Value) -> bool:
    """``kb = symbols('kb')``: a bare symbol under (roughly) its own name is a parameter."""
    return isinstance(value.value, sp.Symbol) and squashed(value.value.name) == squashed(value.name)


def _points_at(value: Value, assignment: Assignment) -> frozenset[str]:
    return frozenset({value.section}) if value.section else file_questions(value.file,
                                                                            assignment)


def _name_fit(value: Value, question: Question, assignment: Assignment) -> int:
    """0: its file or section points at the question, 1: at none, 2: at another question,
    3: at another that takes the name too (``Kbtotal`` in a Q1 file is Q1's before Q2's,
    though Q2 accepts the name)."""
    points_at = _points_at(value, assignment)
    if question.id in points_at:
        return 0
    if not points_at:
        return 1
    return 3 if _claimed(value.name, points_at, assignment) else 2


def _explains(verdict: Verdict) -> bool:
    """Whether a wrong value is one of the question's known mistakes (numbers put in for the
    symbols say nothing about which question a value was meant for)."""
    return bool(verdict.mistakes) and "numeric-values" not in verdict.mistakes


class _Binder:
    """One binding decision over a capture: see the module's docstring for the order."""

    def __init__(self, capture: Capture, assignment: Assignment, table: Judgements) -> None:
        self.values = capture.values
        self.assignment, self.table = assignment, table
        steps = assignment.step_names
        eligible = [i for i, v in enumerate(self.values)
                    if v.name not in steps and not _is_symbol_definition(v)]
        self.candidates = [i for i in eligible if not _from_writeup(self.values[i])]
        self.deferred = [i for i in eligible if _from_writeup(self.values[i])]
        """A write-up's code answers only what no script or notebook answers."""
        self.eligible = eligible
        last: dict[tuple[str, str], int] = {}
        self.series: dict[tuple[str, str], list[int]] = {}  # each name's candidates, in order
        candidates = set(eligible)
        for i, v in enumerate(self.values):
            last[(v.file, v.name)] = i
            if i in candidates:
                self.series.setdefault((v.file, v.name), []).append(i)
        self.latest = {i: last[(v.file, v.name)] for i, v in enumerate(self.values)}
        # each name's last value in each section: a name swept through many values under
        # one heading answers with its last there, never with one of the others
        in_section = {(v.file, v.name, v.section): i for i, v in enumerate(self.values)}
        self.last_in_section = set(in_section.values())
        self.parts = [(q, p) for q in assignment.questions for p in q.parts
                      if not p.answer_kind.textual]
        self.bound: dict[tuple[str, str], Answer] = {}
        self.used: set[int] = set()
        self.headed = capture.headed
        self.notes: dict[str, list[str]] = {}
        self.follows: dict[tuple[str, str, str], int] = {}
        self.moved: list[tuple[int, str, str]] = []  # (candidate, question, its name's)

    def fits(self, i: int, question: Question, part: Part) -> bool:
        return self.table.shape_fits(i, self.values[i].value, question, part)

    def rank(self, i: int, question: Question, part: Part) -> tuple[int, int] | None:
        """(file fit, name rank) of candidate ``i`` as ``part``'s answer, None if unnamed."""
        rank = _name_rank(part, self.values[i].name)
        return None if rank is None else (_name_fit(self.values[i], question, self.assignment),
                                          rank)

    def best_question(self, i: int) -> str | None:
        """The question candidate ``i``'s name and file point at most strongly."""
        ranked = [(r, q.id) for q, p in self.parts if (r := self.rank(i, q, p)) is not None]
        return min(ranked)[1] if ranked else None

    def take(self, i: int, question: Question, part: Part, how: str, guesses: int = 0) -> None:
        v = self.values[i]
        self.bound[(question.id, part.name)] = Answer(
            question.id, part.name, v.value, Source(v.file, v.name, v.cell), how, i, guesses)
        self.used.add(i)

    def free(self, question: Question, part: Part) -> bool:
        return (question.id, part.name) not in self.bound

    def right_answers(self) -> None:
        offers = []
        for question, part in self.parts:
            named_here = self._named_here(question, part)
            for i in self.candidates:
                rank = self.rank(i, question, part)
                if (rank is None and not part.answer_kind.structured) or \
                        not self.fits(i, question, part):
                    continue  # a scalar such as w is every submission's symbol: names only
                if rank is None and (named_here or self.table.foreign(self.values[i].value,
                                                                      question, part)):
                    continue  # a value the student named for this question comes first
                if not self._current(i, question, right=True):
                    continue  # an earlier value of a name whose last value is the answer given
                if _under_another_heading(self.values[i], question, self.headed):
                    continue  # right by chance under another heading: not the one it answers
                if self._flow(i) not in (None, question.id):
                    continue  # the script's flow gives it to another part of the sheet
                if self.table.correct(i, self.values[i].value, question, part):
                    offers.append(((rank is None, rank or (9, 0), self.latest[i] != i, -i),
                                   question, part, i))
        for _, question, part, i in sorted(offers, key=lambda o: o[0]):
            if not self.free(question, part) or i in self.used:
                continue
            named = self.rank(i, question, part) is not None
            counted = not named or self.latest[i] != i
            guesses = self.guesses(question, part) if counted else 0
            self.take(i, question, part, "name" if named else "content", guesses)
            home = self.best_question(i)
            if home is not None and home != question.id:
                self.moved.append((i, question.id, home))

    def named_answers(self) -> None:
        offers = []
        for question, part in self.parts:
            for i in self.candidates:
                rank = self.rank(i, question, part)
                flow = self._in_flow(i, question)
                if rank is None or i in self.used or not (flow or self._current(i, question)):
                    continue
                if _under_another_heading(self.values[i], question, self.headed):
                    continue  # the file has the question's own heading: its answer is there
                if self.table.coerced(i, self.values[i].value, part) is None:
                    continue
                if rank[0] == 3 and (self._explained_at_home(i)
                                     or not self._follows_better(i, question, part)):
                    continue  # claimed by the question its file points at
                unexplained = self._unexplained(i, question, part)
                # among values wrong for no known reason, the computation a file follows
                # decides before its name does
                follows = -self._follows(i, question, part) if unexplained else 0
                offers.append(((unexplained, follows, *rank, not flow, self.latest[i] != i,
                                -i), question, part, i))
        for _, question, part, i in sorted(offers, key=lambda o: o[0]):
            if self.free(question, part) and i not in self.used:
                self.take(i, question, part, "name")

    def _flow(self, i: int) -> str | None:
        """The question candidate ``i`` answers by the script's flow, or None if the flow
        says nothing of it: when a script assigns one name several times and several
        questions accept that name for a part that is not symbolic, its values answer them
        in the sheet's order (``fint = 1.12`` for Part 1, then ``fint = 1.0`` for Part 2);
        earlier values beyond the questions' count were steps on the way.  (A matrix built
        up in a loop, ``Kb += ...``, passes through values that answer nothing; a notebook,
        or a script whose comments name its questions, says by its sections.)"""
        v = self.values[i]
        if v.cell is not None or v.section:
            return None
        claimants = [q.id for q in self.assignment.questions
                     if any(not p.answer_kind.symbolic and _name_rank(p, v.name) is not None
                            for p in q.parts)]
        series = self.series.get((v.file, v.name), [])
        if len(series) < 2 or len(claimants) < 2:
            return None
        position = series.index(i) - max(0, len(series) - len(claimants))
        return claimants[position] if 0 <= position < len(claimants) else ""

    def _in_flow(self, i: int, question: Question) -> bool:
        """Whether candidate ``i`` answers ``question`` by the script's flow."""
        return self._flow(i) == question.id

    def _unexplained(self, i: int, question: Question, part: Part) -> bool:
        """Whether a named value is wrong for ``part`` for no known reason: a value that is a
        known mistake of one question it is named for goes there before one it explains
        nowhere."""
        if not self.fits(i, question, part):
            return True
        return not _explains(self.table.verdict(i, self.values[i].value, question, part))

    def _named_here(self, question: Question, part: Part) -> bool:
        """Whether a last value of some name is named for ``part`` from a file or section that
        points at its question or at none: the student's own answer, which a right value
        found only by content does not displace."""
        return any(self.latest[j] == j and (rank := self.rank(j, question, part)) is not None
                   and rank[0] <= 1 for j in self.candidates)

    def _moved_on(self, i: int, question: Question) -> bool:
        """Whether the last value of candidate ``i``'s name is another question's right
        answer: the name was reused for the next question (a notebook without headings, a
        script edited for Q2 below Q1), so its earlier values are answers of their own."""
        last = self.latest[i]
        return any(self.fits(last, q, p) and self.table.correct(last, self.values[last].value, q, p)
                   for q, p in self.parts if q.id != question.id)

    def _explained_at_home(self, i: int) -> bool:
        """Whether the value is right, or a known mistake, for a question its file points at."""
        home = _points_at(self.values[i], self.assignment)
        return any(not self._unexplained(i, q, p) for q, p in self.parts if q.id in home)

    def _follows(self, i: int, question: Question, part: Part) -> int:
        """How many of the question's steps the value's file computes right, by name."""
        slot = (self.values[i].file, question.id, part.name)
        if slot not in self.follows:
            self.follows[slot] = self.table.within(
                question.id, lambda: agreement(question, part, self.values[i].file,
                                               self.values, self.table), lambda why: 0)
        return self.follows[slot]

    def _follows_better(self, i: int, question: Question, part: Part) -> bool:
        """Whether the value's file follows ``question``'s computation further than that of
        every question its file points at (a Kb script edited in place for Q2 has Q2's 4x6 H
        and Ctip, whatever else went wrong in it)."""
        mine = self._follows(i, question, part)
        return all(mine > self._follows(i, q, p) for q, p in self.parts
                   if q.id in _points_at(self.values[i], self.assignment))

    def _current(self, i: int, question: Question, *, right: bool = False) -> bool:
        """Whether candidate ``i`` may answer ``question``: a name's latest value may; an
        earlier one may answer the section it stands in, if it is the name's last value
        there (a script's section, or a notebook's), or — when the name was
        reused for the next question — the question the name points at most (``right``: for
        a right answer, the question it is right for)."""
        latest = self.latest[i]
        if latest == i:
            return True
        if self.values[i].section:
            return self.values[i].section == question.id and i in self.last_in_section
        if right:
            return self._moved_on(i, question)
        went = next((a.qid for a in self.bound.values() if a.key == latest), None)
        return went is not None and went != question.id and self.best_question(i) == question.id

    def known_mistakes(self) -> None:
        """A question's known mistake, from a file that points at it (a left-finger
        intermediate in some other file is not an attempt at Q2)."""
        for question, part in self.parts:
            if not part.answer_kind.structured or not self.free(question, part):
                continue
            for i in sorted(self.candidates, key=lambda i: -i):
                v = self.values[i]
                if (i in self.used or self.latest[i] != i or not self.fits(i, question, part)
                        or question.id not in file_questions(v.file, self.assignment)):
                    continue
                if _explains(self.table.verdict(i, v.value, question, part)):
                    self.take(i, question, part, "content")
                    break

    def guesses(self, question: Question, part: Part) -> int:
        """How many distinct values of the hand-in are this part's answer or a near variant
        of it (negated, transposed, a few entries off; for a number, a known mistake of it, but
        not a value named for another part or standing in another question's section or
        file: ``leastmu = 1.01`` is no guess at a force).
        A right answer found by its value, or as an earlier value of a name, among many of
        those is a guess.  (Every lone expression of the answer's form counts: any of them
        could be what the student meant.)"""
        kind = part.answer_kind
        seen: list[object] = []
        for j in self.candidates:
            value = self.values[j]
            if not self.fits(j, question, part) or self.table.foreign(value.value, question,
                                                                      part):
                continue
            if not kind.symbolic and self._elsewhere(j, question, part):
                continue  # that one's, not a guess here
            got = self.table.coerced(j, value.value, part)
            counted = kind.symbolic and not kind.structured or self.table.near(
                j, value.value, question, part)
            if counted and all(got != s for s in seen):
                seen.append(got)
        return len(seen)

    def _elsewhere(self, i: int, question: Question, part: Part) -> bool:
        """Whether candidate ``i`` is named for another part and not for ``part``, or stands
        in another question's section or file."""
        home = _points_at(self.values[i], self.assignment)
        if home and question.id not in home:
            return True
        return self.rank(i, question, part) is None and any(
            self.rank(i, q, p) is not None for q, p in self.parts)

    def moves(self) -> None:
        """Say where a named value went to another question than its name points at, unless
        that question is answered under the same name anyway (a name reused per question)."""
        for i, qid, home in self.moved:
            v = self.values[i]
            if any(a.qid == home and a.source.name == v.name and a.source.file == v.file
                   for a in self.bound.values()):
                continue
            moved = f"{v.name} in {v.file} is the answer to {qid}, not to {home}"
            for question in (home, qid):
                self.notes.setdefault(question, []).append(moved)

    def writeups(self) -> None:
        """The parts still free, from the values of the write-ups' code."""
        self.candidates = self.deferred
        self.right_answers()
        self.named_answers()

    def own_names(self) -> None:
        """A number still without an answer takes, for a person to decide, a right value
        under a name of the student's own (``biggest_fx``, not ``fxmax``) that no part takes,
        the name's last value in a file or section pointing at the number's question (a run
        reports only the last value of a name no part takes)."""
        numbers = [i for i in reversed(self.eligible) if _number(self.values[i].value)
                   and not _claimed(self.values[i].name, None, self.assignment)]
        for question, part in self.parts:
            if part.answer_kind.structured or not self.free(question, part):
                continue
            own = [i for i in numbers if self._current(i, question)
                   and question.id in _points_at(self.values[i], self.assignment)]
            for i in own:
                if (i not in self.used and self.fits(i, question, part)
                        and self.table.correct(i, self.values[i].value, question, part)):
                    self.take(i, question, part, "own name", len(own))
                    break

    def written(self, texts: list[Text]) -> None:
        """Each written part: the prose under its question, from a notebook's markdown, a
        write-up's section, a PDF's, or a labelled comment, in that order."""
        order = {"notebook": 0, "write-up": 1, "pdf": 2, "comment": 3}
        for question in self.assignment.questions:
            for part in question.parts:
                if not part.answer_kind.textual:
                    continue
                found = sorted((order.get(x.where, 9), k) for k, x in enumerate(texts)
                               if x.section == question.id)
                if found:
                    text = texts[found[0][1]]
                    self.bound[(question.id, part.name)] = Answer(
                        question.id, part.name, text.text, Source(text.file, None, text.cell),
                        "text", -2 - found[0][1])

    def earlier_right(self) -> None:
        """Mark each answer that is a name's last value under a heading, wrong, where an
        earlier value of the name under that heading is right (an exploration after the
        answer, in its own section): a person decides which the student meant."""
        for question, part in self.parts:
            answer = self.bound.get((question.id, part.name))
            if answer is None or answer.how != "name" or not self.values[answer.key].section:
                continue
            v = self.values[answer.key]
            earlier = [j for j in self.series.get((v.file, v.name), ())
                       if j < answer.key and self.values[j].section == v.section]
            if len({str(self.values[j].value) for j in earlier}) > GUESS_LIMIT:
                continue  # a search: its last value is the answer it found
            if earlier and not self.table.correct(answer.key, v.value, question, part) and any(
                    self.fits(j, question, part)
                    and self.table.correct(j, self.values[j].value, question, part)
                    for j in earlier):
                self.bound[(question.id, part.name)] = replace(answer, earlier_right=True)

    def duplicates(self) -> None:
        """Where other files define the graded answer's name too, say so."""
        for answer in self.bound.values():
            if answer.how != "name":
                continue
            others = sorted({v.file for v in self.values
                             if v.name == answer.source.name and v.file != answer.source.file})
            if others:
                self.notes.setdefault(answer.qid, []).append(
                    f"{answer.source.name} is also defined in {', '.join(others)}; "
                    f"the one graded is in {answer.source.file}")


def _number(value: object) -> bool:
    return isinstance(value, sp.Expr) and value.is_number and bool(value.is_real)


COLUMNS = 8
"""At most this many assembled columns of a section, its last (a loop over ω would give one
an iteration, and each costs a check of its own)."""


def assembled(capture: Capture, assignment: Assignment) -> Capture:
    """``capture`` with values more wherever a part's ``components`` are all numbers: in
    each section of a file (a whole unsectioned script is one), the column of their values
    each time every component has been set anew, and of their latest values at the end if
    some were set again since (the last ``COLUMNS`` of them), named by the components joined
    (``omegax_t, omegay_t, omegaz_t``), each placed after the last component it takes."""
    wanted = {p.components: p.assembled for q in assignment.questions for p in q.parts
              if p.components}
    if not wanted:
        return capture
    runs = []
    for run in capture.runs:
        values = list(run.values)
        for components, name in wanted.items():
            latest: dict[str | None, dict[str, int]] = {}
            fresh: dict[str | None, set[str]] = {}
            columns: dict[str | None, list[list[int]]] = {}  # each section's, in order

            def column(section: str | None) -> None:
                found = [latest[section].get(n) for n in components]
                if None not in found and all(_number(values[i].value) for i in found):
                    columns.setdefault(section, []).append(found)

            for index, value in enumerate(values):
                if value.name in components:
                    latest.setdefault(value.section, {})[value.name] = index
                    fresh.setdefault(value.section, set()).add(value.name)
                    if len(fresh[value.section]) == len(components):
                        column(value.section)
                        fresh[value.section] = set()
            for section, changed in fresh.items():
                if changed:
                    column(section)
            made = [(max(found), replace(values[max(found)], name=name, value=sp.Matrix(
                        [values[i].value for i in found])))
                    for found_in in columns.values() for found in found_in[-COLUMNS:]]
            for index, value in sorted(made, key=lambda m: m[0], reverse=True):
                values.insert(index + 1, value)
        runs.append(replace(run, values=tuple(values)))
    return replace(capture, runs=tuple(runs))


def own_words(capture: Capture, course: frozenset[str]) -> Capture:
    """``capture`` with its prose left as the student wrote it: the handout's own lines (its
    prompts, in a notebook or a script made from it) taken out, and a passage with nothing
    else left out altogether, so that a prompt is never read as a written answer."""
    if not course:
        return capture
    runs = []
    for run in capture.runs:
        texts = tuple(replace(t, text=own) for t in run.texts
                      if (own := students_own(t.text, course)))
        runs.append(replace(run, texts=texts))
    return replace(capture, runs=tuple(runs))


def bind(capture: Capture, assignment: Assignment, table: Judgements) -> Answers:
    """Choose one value per question part (see the module's docstring); the hand-in's prose is
    first its :func:`own_words`, and a part's ``components`` are :func:`assembled` into a
    value of their own."""
    capture = assembled(own_words(capture, table.truth.course_text), assignment)
    binder = _Binder(capture, assignment, table)
    binder.right_answers()
    binder.named_answers()
    binder.known_mistakes()
    binder.writeups()
    binder.own_names()
    binder.written(capture.texts)
    binder.moves()
    binder.duplicates()
    binder.earlier_right()
    notes = {qid: tuple(dict.fromkeys(n)) for qid, n in binder.notes.items()}
    unused = {(q.id, p.name): _unusable(capture, q, p, assignment, table)
              for q, p in binder.parts if binder.free(q, p)}
    return Answers(capture.submission, binder.bound, capture, notes, unused)


def _under_another_heading(value: Value, question: Question, headed: set[tuple[str, str]]
                           ) -> bool:
    """Whether ``value`` stands under the heading of another question in a file that has a
    heading of ``question`` too: a value the student computed for that other question (or
    tried out there), which is not this one's answer, whatever its name or its value (a
    file whose run stopped before that heading's code has the heading still)."""
    return bool(value.section) and value.section != question.id and (
        value.file, question.id) in headed


def _from_writeup(value: Value) -> bool:
    return value.file.lower().endswith((".md", ".markdown"))


def _described(value: object) -> str:
    return f"the text {value[:40]!r}" if isinstance(value, str) else shape_words(value)


def _unusable(capture: Capture, question: Question, part: Part, assignment: Assignment,
              table: Judgements) -> tuple[str, ...]:
    """Why the value named most like ``part``'s answer was not used, for a part left without
    one: the sandbox refused it (too large, not maths, containing itself), it is not the
    kind of value the part asks for, or — in a file meant for this question — its name is
    one of a step's (``Kb1`` is the left finger's term, never an answer)."""
    want = table.truth.stand_in(question, part)
    notes = [(_name_rank(part, r.name), f"{r.name} in {r.file}, but it could not be read "
                                         f"({r.reason})")
             for r in capture.refused if _name_rank(part, r.name) is not None]
    notes += [(_name_rank(part, v.name), f"{v.name} in {v.file}, but it is "
                                         f"{_described(v.value)}, not "
                                         f"{part.answer_kind.wanted(want, part)}")
              for k, v in enumerate(capture.values)
              if _name_rank(part, v.name) is not None and table.coerced(k, v.value, part) is None
              and not _is_symbol_definition(v)]
    headed = capture.headed
    notes += [(_name_rank(part, v.name), f"{v.name} in {v.file}, but under the heading of "
                                         f"{v.section}, not of {question.id}")
              for v in capture.values
              if _name_rank(part, v.name) is not None
              and _under_another_heading(v, question, headed)]
    steps = assignment.step_names
    notes += [(10**6, f"{v.name} in {v.file}, but that name is read as a step of the "
                      f"computation ({steps[v.name].what}), never as an answer")
              for k, v in enumerate(capture.values)
              if v.name in steps and table.coerced(k, v.value, part) is not None
              and question.id in file_questions(v.file, assignment)]
    found = tuple(note for _, note in sorted(notes, key=lambda n: n[0])[:1])
    return found + _named_alike(capture, question, part, assignment, table)


ALIKE = 0.6
"""How alike (difflib's ratio, of squashed names) a student's own name must be to an answer
name to be pointed out as perhaps the answer (``fint_lin`` for ``fint``: 0.73)."""


def _named_alike(capture: Capture, question: Question, part: Part, assignment: Assignment,
                 table: Judgements) -> tuple[str, ...]:
    """For a part left without an answer: the values of the student's own names like its
    answer's (``fint_lin``, ``fxmax_lin``), of the kind it asks for, in a file or under a
    heading that points at its question, which no part takes by name."""
    wanted = [squashed(n) for n in part.names]
    alike: dict[str, list[str]] = {}
    for k, v in enumerate(capture.values):
        if (v.name in assignment.step_names or _from_writeup(v)
                or question.id not in _points_at(v, assignment)
                or _claimed(v.name, None, assignment)):
            continue
        own = squashed(v.name)[:60]
        if not any(SequenceMatcher(None, own, w).ratio() >= ALIKE for w in wanted):
            continue
        if table.coerced(k, v.value, part) is not None:
            alike.setdefault(v.file, [])
            if v.name not in alike[v.file]:
                alike[v.file].append(v.name)
    return tuple(f"{' and '.join(names[:3])} in {file}, named like it: if "
                 f"{'that is' if len(names) == 1 else 'one of them is'} your answer, name it "
                 f"{part.names[0]}" for file, names in list(alike.items())[:2])
