"""Maths of a student's value, written so that no symbol name a student chose can make
markup or a command: presentation MathML for HTML pages, laid out to read like a textbook in
a MathML Core browser (true minus signs, brackets that stretch over a matrix's rows, italic
names), and LaTeX for the Markdown report and the JSON."""

from __future__ import annotations

import html
import re
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any, Callable, Iterator

import sympy as sp
from markupsafe import Markup
from sympy.printing.latex import LatexPrinter
from sympy.printing.mathml import MathMLPresentationPrinter

from autograder.budget import printed
from autograder.report.safetext import printable

MINUS = "\N{MINUS SIGN}"


def mathml(value: Any) -> Markup:
    """Presentation MathML of ``value``, built so that no symbol name can make markup.

    sympy's printer writes text nodes unescaped (so that its own entities, such as
    ``&InvisibleTimes;``, survive).  So every symbol is renamed to its escaped name first,
    which puts all text of the tree in one escaped form, and the tree is written out here:
    each text node unescaped and escaped again, each attribute value escaped.

    Written out, it is made to read like a textbook in a MathML Core browser: a minus
    operator is a true minus (U+2212, also for a negative number, which becomes an operator
    and its magnitude), brackets around a matrix stretch over all its rows, and sympy's
    older ``<mfenced>``, which MathML Core lacks, becomes the same brackets.  Only the
    printer's own ``<mo>`` and ``<mn>`` change: a symbol's name is an ``<mi>``, never one.
    Every name of a symbol is italic, ``kb`` and ``link`` like ``w`` (see
    :class:`_MathMLPrinter`).
    """
    return _once(_mathml, value)


def _mathml(value: Any) -> Markup:
    expr = sp.sympify(value)
    escaped = expr.xreplace({s: sp.Symbol(html.escape(printable(s.name), quote=False))
                             for s in expr.atoms(sp.Symbol)})
    tree = printed(_MathMLPrinter()._print, escaped)
    if isinstance(tree, str):  # not shown: printing it ran out of time
        return Markup(f"<p>{html.escape(tree)}</p>")
    body = _xml(tree)
    return Markup(f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">{body}'
                  "</math>")


LATEX_SPECIAL = {"\\": r"\backslash{}", "{": r"\{", "}": r"\}", "$": r"\$", "#": r"\#",
                 "%": r"\%", "&": r"\&", "_": r"\_", "^": r"\hat{}", "~": r"\tilde{}",
                 "<": r"\lt{}", ">": r"\gt{}", "`": r"\grave{}", "\n": r"\backslash{}\text{n}",
                 "\t": r"\backslash{}\text{t}"}
"""Each character that LaTeX, KaTeX or MathJax reads as more than itself in text or maths
(a command, a group, a switch into maths, a comment, an alignment, a ligature of quotes), and
the HTML brackets, as maths that shows it; a newline and a tab show as ``\\n`` and ``\\t``."""
LATEX_PIECE = re.compile("[%s]|[^%s]+" % ((re.escape("".join(LATEX_SPECIAL)),) * 2))


def latex(value: Any) -> str:
    """LaTeX of ``value``, in which no symbol name a student chose is read as LaTeX.

    A symbol named as a Python identifier (``kb``, ``theta_1``, ``x2``) is printed as sympy
    prints it (``\\theta_{1}``, ``x_{2}``): its name holds no character LaTeX reads
    specially.  Any other name (a student can call ``Symbol`` with any text), and any text
    in the value, is literal text (:func:`latex_text`), so that no ``\\href``, ``$$``,
    unbalanced brace or ``</script>`` in it reaches a Markdown report's maths or the JSON's
    ``answer`` as LaTeX or as HTML."""
    return _once(_latex, value)


def _latex(value: Any) -> str:
    return printed(_LatexPrinter().doprint, value)


_SHOWN: ContextVar[dict[tuple[Callable, int], tuple[Any, Any]] | None] = ContextVar(
    "graspgrade_shown", default=None)


@contextmanager
def printing_once() -> Iterator[None]:
    """Within it, :func:`mathml` and :func:`latex` print each value once: the same object
    shown again (a report and its feedback, each in several formats, show the same answers,
    and every report the same expected ones) is given its first print.  Nested, it is the
    outer one's."""
    token = _SHOWN.set({}) if _SHOWN.get() is None else None
    try:
        yield
    finally:
        if token is not None:
            _SHOWN.reset(token)


def _once(show: Callable[[Any], Any], value: Any) -> Any:
    shown = _SHOWN.get()
    if shown is None:
        return show(value)
    key = (show, id(value))
    if key not in shown:  # (the value is kept with its print, so that its id stays its own)
        shown[key] = (value, show(value))
    return shown[key][1]


def latex_text(text: str) -> str:
    """``text`` as LaTeX maths that shows it character for character: runs of ordinary
    characters in ``\\text{...}``, and each of :data:`LATEX_SPECIAL` as the maths that shows
    it.  No ``<`` or ``>`` is left in it, so it is harmless in HTML too."""
    return "".join(LATEX_SPECIAL.get(piece) or r"\text{%s}" % piece
                   for piece in LATEX_PIECE.findall(printable(text)))


class _LatexPrinter(LatexPrinter):
    """sympy's LaTeX, but a symbol's name is LaTeX only when it is an identifier, and any
    other text is :func:`latex_text`."""

    def _print_Symbol(self, expr: sp.Symbol, style: str = "plain") -> str:
        if expr.name.isidentifier():
            return super()._print_Symbol(expr, style)
        return latex_text(expr.name)

    def emptyPrinter(self, expr: Any) -> str:
        return r"\mathtt{%s}" % latex_text(str(expr))


class _MathMLPrinter(MathMLPresentationPrinter):
    """sympy's presentation MathML, with every ``<mi>`` of a symbol's name italic: MathML
    shows an ``<mi>`` of one letter italic and one of several upright, so ``kb`` and ``link``
    would stand upright beside an italic ``w``.  A function's name (``sin``) stays upright.
    (MathML Core browsers honour only ``mathvariant="normal"``: the report's style sheet
    makes the others italic.)"""

    def _print_Symbol(self, sym: sp.Symbol, style: str = "plain") -> Any:
        element = super()._print_Symbol(sym, style)
        names = [element] if element.tagName == "mi" else element.getElementsByTagName("mi")
        for name in names:
            if len(_plain(name)) > 1 and not name.hasAttribute("mathvariant"):
                name.setAttribute("mathvariant", "italic")
        return element


OPENING, CLOSING = set("([{|\u2016\u27e8\u230a\u2308"), set(")]}|\u2016\u27e9\u230b\u2309")
FENCE = {"fence": "true", "stretchy": "true", "symmetric": "true"}
"""A bracket that grows to the height of what it encloses, centred on the maths axis."""


def _xml(node: Any) -> str:
    if node.nodeType == node.TEXT_NODE:
        return _escaped(html.unescape(node.data))
    tag, children = node.tagName, node.childNodes
    if tag == "mfenced":
        return _fenced_row(node)
    if tag == "mo" and _plain(node) == "-":
        return _element("mo", _attributes(node), MINUS)
    if tag == "mn" and _plain(node).startswith("-"):
        magnitude = _element("mn", _attributes(node), _escaped(_plain(node)[1:]))
        return f"<mrow><mo>{MINUS}</mo>{magnitude}</mrow>"
    inside = [_xml(child) for child in children]
    if tag == "mrow" and _bracketed(children):
        inside[0], inside[-1] = (_operator(_plain(c), _attributes(c) | FENCE)
                                 for c in (children[0], children[-1]))
    return _element(tag, _attributes(node), "".join(inside))


def _escaped(text: str) -> str:
    return html.escape(text, quote=False)


def _attributes(node: Any) -> dict[str, str]:
    return dict(node.attributes.items())


def _element(tag: str, attributes: dict[str, str], inside: str) -> str:
    written = "".join(f' {name}="{html.escape(value)}"' for name, value in attributes.items())
    return f"<{tag}{written}>{inside}</{tag}>"


def _operator(text: str, attributes: dict[str, str]) -> str:
    return _element("mo", attributes, _escaped(text))


def _plain(node: Any) -> str:
    """The text directly inside an element, unescaped."""
    return "".join(html.unescape(c.data) for c in node.childNodes if c.nodeType == c.TEXT_NODE)


def _is(node: Any, tag: str) -> bool:
    return node.nodeType == node.ELEMENT_NODE and node.tagName == tag


def _bracketed(children: list[Any]) -> bool:
    """A row that opens with a bracket and closes with one, around a table (a matrix)."""
    return (len(children) >= 3 and _is(children[0], "mo") and _is(children[-1], "mo")
            and _plain(children[0]) in OPENING and _plain(children[-1]) in CLOSING
            and any(_is(c, "mtable") for c in children[1:-1]))


def _fenced_row(node: Any) -> str:
    """``<mfenced open close separators>`` as MathML Core writes it: a row of operators."""
    def given(name: str, default: str) -> str:
        return node.getAttribute(name) if node.hasAttribute(name) else default

    opening, closing = given("open", "("), given("close", ")")
    separators = "".join(given("separators", ",").split())
    items = [_xml(c) for c in node.childNodes if c.nodeType == c.ELEMENT_NODE]
    parts = [_operator(opening, FENCE)] if opening else []
    for i, item in enumerate(items):
        if i and separators:
            parts.append(_operator(separators[min(i - 1, len(separators) - 1)],
                                   {"separator": "true"}))
        parts.append(item)
    if closing:
        parts.append(_operator(closing, FENCE))
    return _element("mrow", {}, "".join(parts))
