"""Render reports and listings from the jinja2 templates in ``templates/``.

No HTML, Markdown or text report is assembled in Python: the stages hand plain data to a
template, and the template decides how it looks.

Whatever a template prints is made safe for its output by default, as HTML autoescape does:
every ``{{ ... }}`` is made :func:`~autograder.safetext.printable` (no control or bidi
characters in any output), HTML templates are autoescaped, and the Markdown templates of
reports and summaries (the ones that show students' text) escape it as Markdown text.  Only
what a filter below built from escaped parts passes unchanged: MathML (:class:`Markup`),
terminal colours and Markdown fences (:class:`Rendered`).  Nothing is marked ``|safe``.
"""

from __future__ import annotations

import hashlib
import html
import json
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jinja2
import sympy as sp
from markupsafe import Markup
from sympy.printing.mathml import MathMLPresentationPrinter

from autograder.safetext import markdown_fenced, markdown_inline, printable, printable_data
from autograder.storage import cache_dir, write_atomically

if TYPE_CHECKING:
    from autograder.score import Report

STYLES = {"correct": "32", "partial": "33", "incorrect": "31", "missing": "35", "error": "31",
          "needs-review": "36", "dim": "2", "bold": "1"}
"""ANSI colours of the terminal report, by verdict or emphasis."""

FORMATS = {"text": "report/report.txt.j2", "md": "report/report.md.j2",
           "html": "report/report.html.j2"}
SUFFIXES = {"html": "html", "md": "md", "json": "json", "txt": "text"}
"""File suffix -> report format, for reports written to disk."""


def _pretty(value: Any) -> str:
    return sp.pretty(value, use_unicode=True, wrap_line=False)


def _latex(value: Any) -> str:
    return sp.latex(value)


def _short(value: Any, width: int = 60) -> str:
    """One line of ``value``: a newline in a student's symbol name shows as ``\\n``."""
    text = sp.sstr(value).replace("\r", "\\r").replace("\n", "\\n")
    return text if len(text) <= width else text[: width - 1] + "…"


MARKDOWN_ESCAPED = ("report/", "batch/")
"""Markdown templates under these folders show students' text, so everything they print is
Markdown-escaped; the handout's Markdown is the instructor's, and is meant as Markdown."""


class Rendered(str):
    """Text a filter has already made safe for its template's output (terminal colours
    around printable text, a Markdown fence): printed as it is."""


@jinja2.pass_context
def _finalize(context: jinja2.runtime.Context, value: Any) -> Any:
    if isinstance(value, (Rendered, Markup)):
        return value
    text = printable(str(value))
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


def _fenced(text: str, info: str = "") -> Rendered:
    return Rendered(markdown_fenced(str(text), info))


def _mathml(value: Any) -> Markup:
    """Presentation MathML of ``value``, built so that no symbol name can make markup.

    sympy's printer writes text nodes unescaped (so that its own entities, such as
    ``&InvisibleTimes;``, survive).  So every symbol is renamed to its escaped name first,
    which puts all text of the tree in one escaped form, and the tree is written out here:
    each text node unescaped and escaped again, each attribute value escaped."""
    expr = sp.sympify(value)
    escaped = expr.xreplace({s: sp.Symbol(html.escape(printable(s.name), quote=False))
                             for s in expr.atoms(sp.Symbol)})
    body = _xml(MathMLPresentationPrinter()._print(escaped))
    return Markup(f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">{body}'
                  "</math>")


def _xml(node: Any) -> str:
    if node.nodeType == node.TEXT_NODE:
        return html.escape(html.unescape(node.data), quote=False)
    attributes = "".join(f' {name}="{html.escape(value)}"'
                         for name, value in node.attributes.items())
    inside = "".join(_xml(child) for child in node.childNodes)
    return f"<{node.tagName}{attributes}>{inside}</{node.tagName}>"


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
    env.filters.update(pretty=_pretty, latex=_latex, mathml=_mathml, short=_short,
                       paint=_paint, fenced=_fenced)
    env.tests["math"] = lambda value: isinstance(value, (sp.Basic, sp.MatrixBase))
    return env


def render(template: str, **context: Any) -> str:
    """Render ``template`` (a path under ``templates/``) with ``context``."""
    return environment().get_template(template).render(**context)


def render_report(report: "Report", fmt: str, *, color: bool = False,
                  self_check: bool = False) -> str:
    """A report as ``text``, ``md``, ``html`` or ``json`` (DESIGN.md's contract)."""
    if fmt == "json":
        return json.dumps(printable_data(report.to_json()), indent=2, ensure_ascii=False) + "\n"
    return render(FORMATS[fmt], report=report, color=color, self_check=self_check)


def write_reports(report: "Report", folder: Path, suffixes: tuple[str, ...]) -> None:
    """Write ``report`` as ``folder/<submission>.<suffix>`` for each suffix, atomically."""
    for suffix in suffixes:
        write_atomically(folder / f"{report.submission}.{suffix}",
                         render_report(report, SUFFIXES[suffix]))
