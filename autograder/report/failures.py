"""A run's failure as Python would print it, for beside the questions it cost."""

from __future__ import annotations

import re

from autograder.sandbox import RunError

CODE_INDENT = "    "
"""How a syntax error's line of code stands under its message: the text report shows it so,
and the HTML and Markdown reports show the lines so indented as code."""
SCRIPT_SYNTAX = re.compile(r"(?P<message>.*) \(line (?P<line>\d+)(?:, column \d+)?\)")
"""A script's syntax error as the sandbox words it: "invalid syntax (line 12, column 5)"."""
CELL_LINE = re.compile(r"\s*Cell In\[\d+\], line (?P<line>\d+)")
SYNTAX_NAME = re.compile(r"(?:SyntaxError|IndentationError|TabError): (?P<message>.*?)"
                         r"(?: \([^()]*, line \d+\))?$")
"""IPython's lines of a cell's syntax error: where in the cell it is, and the message (the
temporary file its last line names is dropped)."""


def brief(error: RunError) -> str:
    """A failure as Python prints it, for beside a question: the file (and a notebook's
    cell), the line, the kind and the message; a syntax error also its line of code, on a
    line of its own."""
    lines = [line for line in error.message.splitlines() if line.strip()]
    line, text, code = error.line, lines[-1] if lines else "", None
    if error.kind == "syntax" and lines:
        line, text, code = _syntax(lines, line, text)
    where = error.file if error.cell is None else f"{error.file}, cell {error.cell + 1}"
    head = f"{where}{f', line {line}' if line else ''}: {error.kind}: {text}"
    return head if code is None else f"{head}\n{CODE_INDENT}{code.strip()}"


def _syntax(lines: list[str], line: int | None, text: str) -> tuple[int | None, str, str | None]:
    """A syntax error's line, message and line of code, from a script's wording or from
    IPython's traceback of a cell."""
    script = SCRIPT_SYNTAX.fullmatch(lines[0])
    if script:
        return line or int(script["line"]), script["message"], (lines[1:] or [None])[0]
    code = None
    for i, each in enumerate(lines):
        at = CELL_LINE.fullmatch(each)
        if at:
            line, code = int(at["line"]), (lines[i + 1:] or [None])[0]
    named = next((m for m in map(SYNTAX_NAME.search, lines) if m), None)
    return line, named["message"] if named else text, code
