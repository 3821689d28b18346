"""Render reports and listings from the jinja2 templates in ``templates/``.

No HTML, Markdown or text report is assembled in Python: the stages hand plain data to a
template, and the template decides how it looks.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jinja2
import sympy as sp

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
    text = sp.sstr(value)
    return text if len(text) <= width else text[: width - 1] + "…"


@jinja2.pass_context
def _paint(context: jinja2.runtime.Context, text: str, style: str) -> str:
    if not context.get("color"):
        return text
    return f"\x1b[{STYLES.get(style, '0')}m{text}\x1b[0m"


def _mathml(value: Any) -> str:
    body = sp.mathml(sp.sympify(value), printer="presentation")
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">{body}</math>'


def _bytecode_cache() -> jinja2.BytecodeCache | None:
    """Compiled templates kept in the cache folder (saves ~25 ms a run), if it is writable."""
    directory = cache_dir() / "templates"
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
    )
    env.filters.update(pretty=_pretty, latex=_latex, mathml=_mathml, short=_short,
                       paint=_paint)
    env.tests["math"] = lambda value: isinstance(value, (sp.Basic, sp.MatrixBase))
    return env


def render(template: str, **context: Any) -> str:
    """Render ``template`` (a path under ``templates/``) with ``context``."""
    return environment().get_template(template).render(**context)


def render_report(report: "Report", fmt: str, *, color: bool = False,
                  self_check: bool = False) -> str:
    """A report as ``text``, ``md``, ``html`` or ``json`` (DESIGN.md's contract)."""
    if fmt == "json":
        return json.dumps(report.to_json(), indent=2, ensure_ascii=False) + "\n"
    return render(FORMATS[fmt], report=report, color=color, self_check=self_check)


def write_reports(report: "Report", folder: Path, suffixes: tuple[str, ...]) -> None:
    """Write ``report`` as ``folder/<submission>.<suffix>`` for each suffix, atomically."""
    for suffix in suffixes:
        write_atomically(folder / f"{report.submission}.{suffix}",
                         render_report(report, SUFFIXES[suffix]))
