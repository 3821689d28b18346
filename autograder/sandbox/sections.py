"""Where a hand-in's text names its questions: the headings of notebook cells and write-ups,
and comments in scripts.  Every function here reads student text line by line, in one pass:
no regular expression here can backtrack over more than one line.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

Headings = Mapping[str, tuple[str, ...]]
"""The questions a hand-in's text may name: each id, with every spelling a heading may use
for it (its own first, then the assignment's ``headings``, such as a misprint on the sheet)."""

MAX_LINE = 400
"""Characters of a line looked at for a question's name (the rest is text, never a name)."""
MAX_PROSE = 2 * 1024 * 1024
"""Of a write-up, a script, or all of a notebook's markdown, the characters (bytes, of a
file) read for the passages naming questions; the rest is never read as naming one."""


def label(qid: str) -> re.Pattern:
    """How a line starts that names question ``qid``: its id, in any case, as a word of its
    own (``Q4r)``, ``a1:``); an id of a letter and a number may also be written with the
    word for it, spaces and any leading zeros (``Question 2.1``, ``Q 2.1``, ``q02``)."""
    parts = re.fullmatch(r"([A-Za-z])0*(\d+)(\D*.*)", qid)
    if parts is None:
        return re.compile(re.escape(qid) + r"(?![\w.])", re.I)
    letter, number, rest = parts.groups()
    word = {"q": "question", "e": "exercise", "p": "problem"}.get(letter.lower())
    spelt = f"(?:{re.escape(letter)}|{word})" if word else re.escape(letter)
    return re.compile(rf"{spelt}[ \t]{{0,3}}0*{number}[ \t]{{0,2}}{re.escape(rest)}"
                      r"(?![\w]|\.\d)", re.I)


def heading_text(line: str) -> str:
    """A line as a heading would read: without its ``#`` marks, bold marks and the spaces
    around them."""
    text = line[:MAX_LINE].strip()
    text = text.lstrip("#").strip()
    return text[2:].strip() if text.startswith("**") else text


def labels(questions: Headings) -> list[tuple[str, re.Pattern]]:
    """Each question's :func:`label`, one per spelling, longest first (``Q4r`` before
    ``Q4``)."""
    spelled = sorted(((q, s) for q, spellings in questions.items() for s in spellings),
                     key=lambda pair: len(pair[1]), reverse=True)
    return [(q, label(s)) for q, s in spelled]


def _naming(line: str, found: list[tuple[str, re.Pattern]]
            ) -> tuple[str, re.Match] | tuple[None, None]:
    text = heading_text(line)
    for question, pattern in found:
        match = pattern.match(text)
        if match:
            return question, match
    return None, None


def named(line: str, found: list[tuple[str, re.Pattern]]) -> str | None:
    """The question a line names at its start (as a heading, or as plain text), or None."""
    return _naming(line, found)[0]


QUESTION_LIKE = re.compile(r"(?:q|question|exercise|problem)[ \t]{0,3}\d", re.I)
"""How a heading starts that names some question, known to the assignment or not."""


def ends_section(line: str) -> bool:
    """Whether ``line`` is a Markdown heading of a question the assignment does not have
    (``## Q2: the trapezoid`` above Q2.1 and Q2.2): the section before it ends there."""
    return line.lstrip().startswith("#") and bool(QUESTION_LIKE.match(heading_text(line)))


def sections(text: str, questions: Headings, start: str | None = None) -> dict[str, str]:
    """The passages of a Markdown or plain text under each question's heading: from a line
    that names the question to the next that names another, fenced code left out; lines
    before the first such line belong to question ``start``, if it is given."""
    found = labels(questions)
    parts: dict[str, list[str]] = {}
    current, fenced = start, False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            continue
        if fenced:
            continue
        question, match = _naming(line, found) if line.strip() else (None, None)
        if question is not None:
            current = question
            line = heading_text(line)[match.end():].lstrip(" :.)-–—*")
        elif ends_section(line):
            current = None
        if current is not None:
            parts.setdefault(current, []).append(line)
    return {q: "\n".join(lines).strip() for q, lines in parts.items()
            if "\n".join(lines).strip()}


def comments(source: str, questions: Headings) -> dict[str, str]:
    """The comment blocks of a script labelled with a question (``# Q1.3: because ...`` and
    the comment lines after it), by question."""
    found = labels(questions)
    parts: dict[str, list[str]] = {}
    current = None
    for line in source.splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            current = None
            continue
        words = stripped.lstrip("#").strip()
        question, match = _naming(words, found)
        if question is not None:
            current = question
            words = heading_text(words)[match.end():].lstrip(" :.)-–—*")
        if current is not None:
            parts.setdefault(current, []).append(words)
    return {q: "\n".join(lines).strip() for q, lines in parts.items()
            if "\n".join(lines).strip()}


COURSE_LINE = 20
"""Characters a line of prose needs (in its normal form) to be told apart as the course's."""


def normal_form(line: str) -> str:
    """A line of prose as it is compared with the course's own: lower case, letters and
    digits only, one space between words."""
    return " ".join("".join(c if c.isalnum() else " " for c in line[:MAX_LINE].lower()).split())


def students_own(text: str, course: frozenset[str]) -> str:
    """``text`` without the lines the course wrote (the handout's prompts, which a notebook or
    a script made from it still holds): a line is the course's when its normal form is one
    of ``course``'s, or a long enough piece of one."""
    kept = []
    for line in text.splitlines():
        form = normal_form(line)
        if form and (form in course or len(form) >= COURSE_LINE
                     and any(form in c for c in course)):
            continue
        kept.append(line)
    return "\n".join(kept).strip()