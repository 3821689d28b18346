"""Student text made harmless for where it is shown: terminals, Markdown, CSV, JSON.

Everything a submission controls (symbol and variable names, file names, exception messages,
LMS metadata) is hostile wherever it is rendered.  This module is the one place that decides
what it may contain there:

- :func:`printable` (everywhere): control characters (C0 but tab and newline, DEL, C1) and
  the bidirectional and line-separator format characters become visible escapes such as
  ``\\x1b`` or ``\\u202e``, so no text can move a terminal's cursor, clear it, recolour it,
  or reorder what a reader sees;
- :func:`markdown_inline` and :func:`markdown_fenced` (Markdown reports): no markup, link,
  table cell or code fence can come from the text;
- :func:`csv_text` (every CSV written): no cell is read as a formula by a spreadsheet;
- :func:`clause` (a comment or note inside the grader's sentence): no doubled period.

HTML is escaped by jinja2's autoescape (and MathML in :mod:`autograder.report.render`).  Standard
library only: the batch's progress display imports it.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Iterable
from typing import Any

UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029"
                    "\u202a-\u202e\u2066-\u2069]")
"""C0 controls but tab and newline, DEL, C1 controls, bidi marks, embeddings, overrides and
isolates, and the Unicode line and paragraph separators."""


def _visible(match: re.Match) -> str:
    code = ord(match.group())
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text: str) -> str:
    """``text`` with every character of :data:`UNSAFE` shown as its escape (``\\x1b``);
    a Windows line end is a newline."""
    return UNSAFE.sub(_visible, text.replace("\r\n", "\n"))


def one_line(text: str) -> str:
    """:func:`printable` ``text`` on one line: a newline shows as ``\\n``, so that a
    student's name cannot start a line of its own in a terminal or a log."""
    return printable(text).replace("\n", "\\n")


def printable_data(value: Any) -> Any:
    """:func:`printable` applied to every string (keys too) of a JSON-like value."""
    if isinstance(value, str):
        return printable(value)
    if isinstance(value, dict):
        return {printable_data(k): printable_data(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [printable_data(v) for v in value]
    return value


MARKDOWN_INLINE = str.maketrans({"&": "&amp;", "<": "&lt;", ">": "&gt;", "\\": "\\\\",
                                 "`": "\\`", "*": "\\*", "_": "\\_", "[": "\\[", "]": "\\]",
                                 "|": "\\|", "~": "\\~", "$": "\\$", "\n": " ", "\t": " "})
BLOCK_START = re.compile(r"^(\s*(?:\d+)?)([#+\-=]|(?<=\d)[.)])(?=[#+\-=\s]|$)")
"""What would open a heading, list, quote or setext underline at the start of a line."""


def markdown_inline(text: str) -> str:
    """``text`` as literal Markdown text on one line (a list item, a table cell, a heading):
    HTML-escaped (which every Markdown flavour honours), with emphasis, code, link, table,
    strike-through and math characters backslash-escaped and newlines made spaces."""
    escaped = printable(text).translate(MARKDOWN_INLINE)
    return BLOCK_START.sub(lambda m: m.group(1) + "\\" + m.group(2), escaped, count=1)


def markdown_fenced(text: str, info: str = "") -> str:
    """``text`` in a fenced block whose fence is longer than any run of backticks inside it,
    so nothing in it can close the block; ``info`` names its language (``math``)."""
    text = printable(text)
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * max(3, longest + 1)
    return f"{fence}{info}\n{text}\n{fence}"


def clause(text: str) -> str:
    """``text`` as a clause inside one of the grader's sentences, which end it themselves:
    without the final period it may have (a TA's comment "sign convention accepted."), so
    that no sentence ends in ".." and no list of clauses reads ".;"."""
    return text.rstrip().rstrip(".").rstrip()


FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\uff1d", "\uff0b", "\uff0d", "\uff20")
"""What makes a spreadsheet read a text cell as a formula (OWASP's list, and the fullwidth
forms of = + - @, which some spreadsheets take for them)."""


def csv_cell(value: Any) -> str:
    """A cell: numbers as numbers (``%g``; a negative number is data, never prefixed), text
    made :func:`printable` and, when it could start a formula, prefixed with a single quote."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:g}"
    text = printable(str(value))
    return "'" + text if text.startswith(FORMULA_START) else text


def csv_text(rows: Iterable[Iterable[Any]]) -> str:
    """The one CSV writer: ``rows`` (a header first) as CSV text, every cell through
    :func:`csv_cell`."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerows([csv_cell(cell) for cell in row] for row in rows)
    return buffer.getvalue()
