"""Render reports and listings from the jinja2 templates in ``templates/``.

No HTML, Markdown or text report is assembled in Python: the stages hand plain data to a
template, and the template decides how it looks.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from typing import Any

import jinja2
import sympy as sp


def _pretty(value: Any) -> str:
    return sp.pretty(value, use_unicode=True, wrap_line=False)


def _latex(value: Any) -> str:
    return sp.latex(value)


def _mathml(value: Any) -> str:
    body = sp.mathml(sp.sympify(value), printer="presentation")
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">{body}</math>'


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    """The template environment: templates ship as package data of ``templates``."""
    root = resources.files("templates")
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(root)),
        autoescape=jinja2.select_autoescape(enabled_extensions=("html", "html.j2")),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
    )
    env.filters.update(pretty=_pretty, latex=_latex, mathml=_mathml)
    return env


def render(template: str, **context: Any) -> str:
    """Render ``template`` (a path under ``templates/``) with ``context``."""
    return environment().get_template(template).render(**context)
