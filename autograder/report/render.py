"""Render reports and listings from the jinja2 templates in ``templates/``.

No HTML, Markdown or text report is assembled in Python: the stages hand plain data to a
template, and the template decides how it looks.

Whatever a template prints is made safe for its output by default, as HTML autoescape does:
every ``{{ ... }}`` is made :func:`~autograder.report.safetext.printable` (no control or bidi
characters in any output), HTML templates are autoescaped, and the Markdown templates of
reports and summaries (the ones that show students' text) escape it as Markdown text.  Only
what a filter below built from escaped parts passes unchanged: MathML (:class:`Markup`),
terminal colours and Markdown fences (:class:`Rendered`).  Nothing is marked ``|safe``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Protocol

import jinja2
import sympy as sp
from markupsafe import Markup

from autograder.budget import printed
from autograder.report.failures import CODE_INDENT
from autograder.report.mathml import MINUS, latex, mathml, printing_once
from autograder.report.safetext import (
    clause,
    markdown_fenced,
    markdown_inline,
    one_line,
    printable,
    printable_data,
)
from autograder.storage import cache_dir, write_atomically

STYLES = {"correct": "32", "partial": "33", "incorrect": "31", "missing": "35", "error": "31",
          "needs-review": "36", "dim": "2", "bold": "1"}
"""ANSI colours of the terminal report, by verdict or emphasis."""

VERDICT_COLOURS = {"correct": "#1a7f37", "partial": "#9a6700", "incorrect": "#cf222e",
                   "missing": "#8250df", "error": "#bc4c00", "needs-review": "#0969da"}
"""The colour of each verdict in every HTML page (the report's badges, the class summary's
bars and cells): white text is readable on each.  ``error`` (a file that failed to run) is
orange, apart from ``incorrect`` (an answer judged wrong): the two ask different things of a
TA, and they sit side by side in the summary's bars."""

FORMATS = {"text": "report/report.txt.j2", "md": "report/report.md.j2",
           "html": "report/report.html.j2"}
SUFFIXES = {"html": "html", "md": "md", "json": "json", "txt": "text"}
"""File suffix -> report format, for reports written to disk."""


def _pretty(value: Any) -> str:
    return printed(lambda v: sp.pretty(v, use_unicode=True, wrap_line=False), value)


def _short(value: Any, width: int = 60) -> str:
    """One line of ``value``: a newline in a student's symbol name shows as ``\\n``."""
    text = printed(sp.sstr, value).replace("\r", "\\r").replace("\n", "\\n")
    return text if len(text) <= width else text[: width - 1] + "…"


MARKDOWN_ESCAPED = ("report/", "batch/", "changes/")
"""Markdown templates under these folders show students' text, so everything they print is
Markdown-escaped; the handout's Markdown is the instructor's, and is meant as Markdown."""


class Rendered(str):
    """Text a filter has already made safe for its template's output (terminal colours
    around printable text, a Markdown fence): printed as it is."""


@jinja2.pass_context
def _finalize(context: jinja2.runtime.Context, value: Any) -> Any:
    if isinstance(value, (Rendered, Markup)):
        return value
    text = printable(value if isinstance(value, str) else printed(str, value))
    name = context.name or ""
    if name.endswith(".md.j2") and name.startswith(MARKDOWN_ESCAPED):
        return markdown_inline(text)
    return text


@jinja2.pass_context
def _paint(context: jinja2.runtime.Context, text: str, style: str) -> Rendered:
    text = printable(str(text))
    if not context.get("color"):
        return Rendered(text)
    return Rendered(f"\x1b[{STYLES.get(style, '0')}m{text}\x1b[0m")


def _fenced(text: str, info: str = "", indent: int = 0) -> Rendered:
    """A Markdown fence around ``text``, each line indented by ``indent`` spaces (to stand in
    a list item)."""
    lines = markdown_fenced(str(text), info).split("\n")
    return Rendered("\n".join(" " * indent + line for line in lines))


def _feedback_items(q: Any) -> list[dict[str, Any]]:
    """A question's feedback as the HTML and Markdown reports list it, in the order of its
    text: one item a line, with ``mistake`` the code of a catalogued mistake's line
    (``[code] sentence``, whose text is then the sentence) and ``code`` the line of code
    that a syntax error's message has under it."""
    mistakes = {f"[{code}] {sentence}": (code, sentence) for code, sentence in q.sentences}
    items: list[dict[str, Any]] = []
    for line in q.feedback.splitlines():
        if line.startswith(CODE_INDENT) and line.strip() and items and not items[-1]["code"]:
            items[-1]["code"] = line.strip()
        elif line.strip():
            code, sentence = mistakes.get(line, (None, line))
            items.append({"text": sentence, "mistake": code, "code": None})
    return items


TABLE_LIMIT = 30
"""Rows, and columns, of a table-kind value shown in an HTML table; the rest is left off."""


def _cells(value: Any) -> dict[str, Any] | None:
    """A table-kind value (a matrix, or a list of equally long lists) as an HTML table's
    rows of text, or None when it is no such table.

    A first row of strings over rows that are not all strings is the table's header.  A
    number's minus is a true minus; a string is shown as the student wrote it.  At most
    ``TABLE_LIMIT`` rows and columns are kept, and ``cut`` says whether any was left off."""
    rows = value.tolist() if isinstance(value, sp.MatrixBase) else value
    if not (isinstance(rows, (list, tuple)) and rows
            and all(isinstance(r, (list, tuple)) and r for r in rows)
            and len({len(r) for r in rows}) == 1):
        return None
    header = None
    if len(rows) > 1 and all(isinstance(c, str) for c in rows[0]) and not all(
            isinstance(c, str) for r in rows[1:] for c in r):
        header, rows = rows[0], rows[1:]
    cut = len(rows) > TABLE_LIMIT or len(rows[0]) > TABLE_LIMIT
    return {"header": None if header is None else [_cell(c) for c in header[:TABLE_LIMIT]],
            "rows": [[_cell(c) for c in r[:TABLE_LIMIT]] for r in rows[:TABLE_LIMIT]],
            "cut": cut}


def _cell(value: Any) -> str:
    text = _short(value, 40)
    number = isinstance(value, (int, float, sp.Number)) and not isinstance(value, bool)
    return MINUS + text[1:] if number and text.startswith("-") else text


def _bytecode_cache() -> jinja2.BytecodeCache | None:
    """Compiled templates kept in the cache folder (saves ~25 ms a run), if it is writable.

    jinja2 keys compiled templates by their source only, while how they escape is compiled
    in from this module's environment: so the folder is keyed by this module's source too,
    and a template compiled by an older graspgrade is never run by a newer one."""
    key = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]
    directory = cache_dir() / "templates" / key
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return jinja2.FileSystemBytecodeCache(str(directory))


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    """The template environment: templates ship as package data of ``templates``."""
    root = resources.files("templates")
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(root)),
        bytecode_cache=_bytecode_cache(),
        autoescape=jinja2.select_autoescape(enabled_extensions=("html", "html.j2")),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
        finalize=_finalize,
    )
    env.filters.update(pretty=_pretty, latex=latex, mathml=mathml, short=_short,
                       paint=_paint, fenced=_fenced,
                       one_line=lambda value: one_line(str(value)), cells=_cells,
                       clause=lambda value: clause(str(value)), feedback_items=_feedback_items)
    env.globals["verdict_colours"] = VERDICT_COLOURS
    env.tests["math"] = lambda value: isinstance(value, (sp.Basic, sp.MatrixBase))
    return env


def render(template: str, **context: Any) -> str:
    """Render ``template`` (a path under ``templates/``) with ``context``."""
    return environment().get_template(template).render(**context)


class RenderableReport(Protocol):
    """What rendering asks of a graded report: the name of its submission, its JSON form
    and its student view; the report templates read the rest of it by name."""

    @property
    def submission(self) -> str: ...

    def to_json(self) -> dict: ...

    def student_view(self) -> "RenderableReport": ...


def render_report(report: RenderableReport, fmt: str, *, color: bool = False,
                  self_check: bool = False) -> str:
    """A report as ``text``, ``md``, ``html`` or ``json`` (the JSON is :meth:`Report.to_json`)."""
    if fmt == "json":
        return json.dumps(printable_data(report.to_json()), indent=2, ensure_ascii=False) + "\n"
    return render(FORMATS[fmt], report=report, color=color, self_check=self_check)


SELF_CHECK_FORMATS = ("text", "json")


def self_check_report(report: RenderableReport, fmt: str = "text", *,
                      color: bool = False) -> str:
    """What ``graspgrade check`` prints: the student view of ``report`` (see
    :meth:`~autograder.report.model.Report.student_view`) as ``text`` or ``json``, whatever view
    ``report`` was graded for.  The JSON is :meth:`Report.to_json` of the student view: the
    keys of ``grade --format json`` without any ``expected``."""
    if fmt not in SELF_CHECK_FORMATS:
        raise ValueError(f"a self-check is {' or '.join(SELF_CHECK_FORMATS)}, not {fmt!r}")
    return render_report(report.student_view(), fmt, color=color, self_check=True)


def with_files(report: Any, folder: Path, stem: str) -> Any:
    """Write what a report shows beside it into ``folder/<stem>.files/`` (in place of an
    earlier report's): the figures the hand-in drew (``figure-<n>.png``) and its PDF
    write-ups, and return the report that links them."""
    files = folder / f"{stem}.files"
    for old in sorted(files.iterdir()) if files.is_dir() else ():
        old.unlink()
    for index, figure in enumerate(report.figures):
        write_atomically(files / f"figure-{index + 1}.png", figure.png)
    pages, taken = [], set()
    for run in report.runs:
        if run.document is not None:  # (named as handed in, unless too long or taken:
            name, n = Path(run.file).name, 0  # q1/a.pdf and q2/a.pdf are two write-ups)
            while len(name.encode("utf-8")) > 100 or name in taken:
                n += 1
                name = f"write-up-{n}.pdf"
            taken.add(name)
            write_atomically(files / name, run.document)
            pages.append((f"The write-up {run.file} as handed in", f"{files.name}/{name}"))
    written = report.figures or pages
    return dataclasses.replace(report, figure_folder=files.name if written else None,
                               pages=report.pages + tuple(pages))


def write_reports(report: Any, folder: Path, suffixes: tuple[str, ...]) -> None:
    """Write ``report`` as ``folder/<submission>.<suffix>`` for each suffix, atomically, with
    its figures beside them."""
    report = with_files(report, folder, report.submission)
    with printing_once():
        for suffix in suffixes:
            write_atomically(folder / f"{report.submission}.{suffix}",
                             render_report(report, SUFFIXES[suffix]))
