"""Where a hand-in's text names its questions: the headings of notebook cells and write-ups,
and comments in scripts.  Every function here reads student text line by line, in one pass:
no regular expression here can backtrack over more than one line.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping

Headings = Mapping[str, tuple[str, ...]]
"""The questions a hand-in's text may name: each id, with every spelling a heading may use
for it (its own first, then the assignment's ``headings``, such as a misprint on the sheet)."""

MAX_LINE = 400
"""Characters of a line looked at for a question's name (the rest is text, never a name)."""
MAX_PROSE = 2 * 1024 * 1024
"""Of a write-up, a script, or all of a notebook's markdown, the characters (bytes, of a
file) read for the passages naming questions; the rest is never read as naming one."""


QUESTION_WORDS = {"q": "question", "e": "exercise", "p": "problem", "t": "task"}
"""The words a sheet numbers its questions with: an id of one of these letters may be written
with any of them (``Problem 7.1`` for the id ``Q7.1``)."""


def label(qid: str) -> re.Pattern:
    """How a line starts that names question ``qid``: its id, in any case, as a word of its
    own (``Q4r)``, ``a1:``); an id of a letter and a number may also be written with a word
    for it, spaces and any leading zeros (``Question 2.1``, ``Problem 2.1``, ``Q 2.1``,
    ``q02``), and one numbered like ``Q2.1`` by its number alone before a colon or a
    parenthesis (``2.1)``, ``2.1:``; ``1)`` is an item of a list)."""
    parts = re.fullmatch(r"([A-Za-z])0*(\d+)(\D*.*)", qid)
    if parts is None:
        return re.compile(re.escape(qid) + r"(?![\w.])", re.I)
    letter, number, rest = parts.groups()
    spelt = re.escape(letter)
    if letter.lower() in QUESTION_WORDS:
        spelt = "|".join([spelt, *QUESTION_WORDS.values()])
    numbered = rf"0*{number}[ \t]{{0,2}}{re.escape(rest)}(?![\w]|\.\d)"
    bare = rf"|{numbered}(?=[ \t]*[:)])" if re.fullmatch(r"\.\d+", rest) else ""
    return re.compile(rf"(?:(?:{spelt})[ \t]{{0,3}}{numbered}{bare})", re.I)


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


HEADING_MARK = re.compile(r"[ \t]*(?:[:.)\]=\-–—]|$)")
"""What follows a question's name on a plain line that names the question wherever the line
stands (``Q7: ...``, ``Problem 7.1 — ...``, ``Q7.1`` alone)."""


def _marked_up(line: str) -> bool:
    return line.lstrip().startswith(("#", "**"))


def named_lines(text: str, found: list[tuple[str, re.Pattern]]
                ) -> Iterator[tuple[str, str | None, re.Match | None]]:
    """Each line of ``text`` with the question it names at its start (None if none), and the
    match of that question's name: as a heading, in bold, or as plain text.  A plain line in
    the middle of a paragraph names one only when a mark follows the name: ``... my plot
    shows the line of`` / ``Q2.1 beside the circle.`` goes on with its sentence, where
    ``Q2.1: a line`` starts Q2.1's passage."""
    going_on = False
    for line in text.splitlines():
        question, match = _naming(line, found) if line.strip() else (None, None)
        if (question is not None and going_on and not _marked_up(line)
                and not HEADING_MARK.match(heading_text(line), match.end())):
            question = match = None
        going_on = bool(line.strip()) and question is None and not _marked_up(line)
        yield line, question, match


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
    for line, question, match in named_lines(text, found):
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
            continue
        if fenced:
            continue
        if question is not None:
            current = question
            line = heading_text(line)[match.end():].lstrip(" :.)-–—*")
        elif ends_section(line):
            current = None
        if current is not None:
            parts.setdefault(current, []).append(line)
    return {q: "\n".join(lines).strip() for q, lines in parts.items()
            if "\n".join(lines).strip()}


CODE_AFTER_A_NAME = re.compile(r"[ \t]*(?:[=,(\[{+*/%<>!@&|^]|\.[A-Za-z_])")
"""What follows a name in a line of commented-out code (``# q1, q2 = symbols(...)``,
``# q1.subs(...)``): such a comment names no question, though ``q1`` is spelt like one."""


def _comment(line: str) -> str | None:
    """The words of a script's line that is a comment (``# ## Q2.2: four fingers`` gives
    ``## Q2.2: four fingers``), None for a line of code."""
    stripped = line.strip()
    return stripped.lstrip("#").strip() if stripped.startswith("#") else None


def _comment_naming(words: str, found: list[tuple[str, re.Pattern]]
                    ) -> tuple[str, re.Match] | tuple[None, None]:
    question, match = _naming(words, found)
    if question is not None and CODE_AFTER_A_NAME.match(heading_text(words), match.end()):
        return None, None
    return question, match


def script_lines(source: str) -> list[str]:
    """A script's lines as Python numbers them (only ``\n``, ``\r\n`` and ``\r`` end one)."""
    return source.replace("\r\n", "\n").replace("\r", "\n").split("\n")


CELL_MARK = re.compile(r"#[ \t]?%%(?P<kind>[ \t]*\[(?:markdown|md)\])?(?P<title>.*)")
"""A cell's first line in a script of percent-format cells (``# %% [markdown]``, or
``# %% Q7.2 the circle``: a code cell with a title)."""


def script_sections(source: str, questions: Headings) -> list[str | None]:
    """The question section of every line of a script (index 0 is line 1), as a notebook's
    markdown gives its cells' (:func:`autograder.sandbox.notebooks.cell_sections`): the
    question the last comment naming one named, None before the first and after a commented
    heading of a question the assignment does not have (``# ## Q2: ...`` above Q2.1).  A
    comment names a question as a heading does: ``# Q2.2``, ``# Q2.2: the circle``,
    ``# ## Q2.2 the circle``, not ``# Q1 with numeric angles, Q5 as booleans`` (a sentence
    about the file).  A script of percent-format cells is read as the notebook it is: its
    markdown cells, the cells' titles and the comments a code cell starts with name
    questions, the comments among its code do not (``# Q2.1 was a line, now a circle:`` above
    Q2.2's numbers)."""
    found = labels(questions)
    lines = script_lines(source)
    cells = any(CELL_MARK.match(line) for line in lines)
    sections, current, prose, leading = [], None, not cells, False
    for line in lines:
        mark = CELL_MARK.match(line) if cells else None
        question = None
        if mark:
            prose, leading = bool(mark["kind"]), not mark["kind"]
            words: str | None = mark["title"].strip()
            question = _comment_naming(words, found)[0]
        else:
            comment = not cells or leading  # (not a markdown cell's line)
            words = _comment(line) if prose or leading else None
            leading = leading and (words is not None or not line.strip())
            if words:
                question, match = _comment_naming(words, found)
                headed = _marked_up(words) or HEADING_MARK.match(heading_text(words),
                                                                  match.end()) if match else 0
                if comment and question is not None and not headed:
                    question = None  # a sentence about it: "# Q1 with numeric angles, ..."
        if words:
            current = question or (None if ends_section(words) else current)
        sections.append(current)
    return sections


def comments(source: str, questions: Headings) -> dict[str, str]:
    """The comment blocks of a script labelled with a question (``# Q1.3: because ...`` and
    the comment lines after it), by question."""
    found = labels(questions)
    parts: dict[str, list[str]] = {}
    current = None
    for line in script_lines(source):
        words = _comment(line)
        if words is None:
            current = None
            continue
        question, match = _comment_naming(words, found)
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