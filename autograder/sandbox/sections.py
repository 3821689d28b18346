"""Where a hand-in's text names its questions: the headings of notebook cells and write-ups,
and comments in scripts.  Every function here reads student text line by line, in one pass:
no regular expression here can backtrack over more than one line.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

MAX_LINE = 400
"""Characters of a line looked at for a question's name (the rest is text, never a name)."""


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


def labels(questions: Iterable[str]) -> list[tuple[str, re.Pattern]]:
    """Each question's :func:`label`, longest id first (``Q4r`` before ``Q4``)."""
    return [(q, label(q)) for q in sorted(questions, key=len, reverse=True)]


def named(line: str, found: list[tuple[str, re.Pattern]]) -> str | None:
    """The question a line names at its start (as a heading, or as plain text), or None."""
    text = heading_text(line)
    return next((q for q, pattern in found if pattern.match(text)), None)


def sections(text: str, questions: Iterable[str]) -> dict[str, str]:
    """The passages of a Markdown or plain text under each question's heading: from a line
    that names the question to the next that names another, fenced code left out."""
    found = labels(questions)
    parts: dict[str, list[str]] = {}
    current, fenced = None, False
    for line in text.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            continue
        if fenced:
            continue
        question = named(line, found) if line.strip() else None
        if question is not None:
            current = question
            rest = heading_text(line)
            match = dict(found)[question].match(rest)
            line = rest[match.end():].lstrip(" :.)-–—*")
        if current is not None:
            parts.setdefault(current, []).append(line)
    return {q: "\n".join(lines).strip() for q, lines in parts.items()
            if "\n".join(lines).strip()}


def comments(source: str, questions: Iterable[str]) -> dict[str, str]:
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
        question = named(words, found)
        if question is not None:
            current = question
            match = dict(found)[question].match(heading_text(words))
            words = heading_text(words)[match.end():].lstrip(" :.)-–—*")
        if current is not None:
            parts.setdefault(current, []).append(words)
    return {q: "\n".join(lines).strip() for q, lines in parts.items()
            if "\n".join(lines).strip()}
