"""A submission's executed notebook as one HTML page, for the TA who reads it beside the report.

The notebook is the student's, and so is everything in it: markdown, cell sources, outputs,
metadata.  The page is built so that opening it runs no script and loads nothing, whatever
the notebook holds:

1. the notebook is bounded and trimmed before it is rendered: each output keeps only plain
   text, HTML, Markdown, LaTeX and PNG/JPEG/SVG images (no JavaScript, widgets, PDF or
   other types), long texts are cut with a visible note, oversized images are left out, and
   past a total size the rest of the outputs are replaced by a note; metadata that makes
   nbconvert write an ``<iframe>`` or a reference to a file is dropped, and the code is
   highlighted as Python whatever language the notebook claims;
2. nbconvert's :class:`~nbconvert.HTMLExporter` renders it with ``sanitize_html`` on (its
   ``clean_html`` filter runs over markdown, HTML outputs and highlighted code, and no
   JavaScript or widget output is written), with the ``basic`` template, which writes the
   cells only: none of the other templates' require.js, MathJax or Mermaid ``<script>``
   tags from CDNs (TeX shows as its source);
3. the cells' HTML is written out once more through an allowlist of tags and attributes:
   an ``href`` may only point within the page and an ``src`` only be an embedded
   ``data:image/...``, so no link or image refers to the network or to a file, and text
   is made printable as in every report (no control or bidi characters);
4. the page carries a Content-Security-Policy, its first element, that allows no script,
   no request and no frame: styles inline and images from ``data:`` only.

Whatever cannot be read as a notebook or rendered gives a small page that says so, with the
reason escaped: :func:`notebook_html` never raises.
"""

from __future__ import annotations

import base64
import binascii
import html
import logging
import re
import threading
from html.parser import HTMLParser
from typing import Any

from markupsafe import Markup

from autograder.report.render import render
from autograder.report.safetext import printable

MAX_NOTEBOOK_CHARS = 64_000_000
"""Executed notebooks longer than this are not parsed at all (the sandbox caps them lower)."""
MAX_TEXT_CHARS = 20_000
"""Characters of one cell's source or one text output kept; the rest is cut with a note."""
MAX_IMAGE_CHARS = 2_000_000
"""Characters (base64 or SVG text) of one image kept; a larger one is left out, with a note."""
MAX_PAGE_CHARS = 6_000_000
"""Characters of sources and outputs in all; past it, outputs are replaced by a note."""

KEPT_TYPES = ("text/plain", "text/html", "text/markdown", "text/latex", "image/png",
              "image/jpeg", "image/svg+xml")
"""The output types shown: each is escaped text, sanitized HTML or an image."""
BASE64 = re.compile(r"[A-Za-z0-9+/=\s]*")


LOG = logging.getLogger(__name__)
LOG.setLevel(logging.ERROR)  # not nbconvert's advice on missing alt texts, in a batch's output


class Unrenderable(ValueError):
    """A notebook that is not shown, and why, in words for the page."""


def notebook_html(executed: str, title: str) -> str:
    """The executed notebook ``executed`` (its JSON text) as a self-contained HTML page
    headed ``title``; a page saying why, if it cannot be read or rendered."""
    try:
        body = _export(_bounded(_read(executed)))
    except Exception as problem:  # a hostile notebook may break nbformat or nbconvert anywhere
        return render("notebook/notebook.html.j2", title=title, body=None,
                      problem=_reason(problem))
    return render("notebook/notebook.html.j2", title=title, body=Markup(body), problem=None)


def _reason(problem: Exception) -> str:
    words = str(problem).strip() or type(problem).__name__
    if not isinstance(problem, Unrenderable):
        words = f"{type(problem).__name__}: {words}"
    return words if len(words) <= 500 else words[:499] + "…"


def _read(executed: str) -> Any:
    import nbformat

    if not isinstance(executed, str):
        raise Unrenderable(f"expected the notebook's JSON text, got {type(executed).__name__}")
    if len(executed) > MAX_NOTEBOOK_CHARS:
        raise Unrenderable(f"the notebook is {len(executed):,} characters long, over the "
                           f"{MAX_NOTEBOOK_CHARS:,} shown")
    try:
        notebook = nbformat.reads(executed, as_version=4)
    except Exception as problem:
        raise Unrenderable(f"not a notebook: {problem}") from None
    try:
        nbformat.validate(notebook)
    except Exception as problem:
        raise Unrenderable(f"not a valid notebook: {str(problem).splitlines()[0]}") from None
    return notebook


# ----------------------------------------------------------------------------- bounding

def _cut(text: Any, limit: int = MAX_TEXT_CHARS) -> str:
    text = "".join(text) if isinstance(text, list) else str(text)
    if len(text) <= limit:
        return text
    return (text[:limit] + f"\n… [{len(text) - limit:,} more characters not shown: "
            f"the page keeps {limit:,} per cell or output]")


def _note(words: str) -> Any:
    from nbformat.v4 import new_output

    return new_output("display_data", data={"text/plain": words})


class _Budget:
    """Characters of the page so far, against :data:`MAX_PAGE_CHARS`."""

    def __init__(self) -> None:
        self.used = 0

    def spend(self, chars: int) -> None:
        self.used += chars


def _bounded(notebook: Any) -> Any:
    """``notebook`` trimmed to what the page shows (see the module's docstring)."""
    notebook.metadata = {"language_info": {"name": "python"}}
    budget = _Budget()
    for cell in notebook.cells:
        cell.source = _cut(cell.source)
        cell.metadata = {}
        cell.pop("attachments", None)
        budget.spend(len(cell.source))
        if cell.cell_type == "code":
            cell.outputs = _outputs(cell.outputs, budget)
    return notebook


def _outputs(outputs: list, budget: _Budget) -> list:
    kept: list = []
    for index, output in enumerate(outputs):
        if budget.used > MAX_PAGE_CHARS:
            return kept + [_note(f"[{len(outputs) - index:,} more outputs not shown: the page "
                                 f"already holds {MAX_PAGE_CHARS:,} characters]")]
        kind = output.get("output_type")
        if kind == "stream":
            output.text = _cut(output.get("text", ""))
            budget.spend(len(output.text))
            kept.append(output)
        elif kind == "error":
            output.traceback = [_cut("\n".join(map(str, output.get("traceback", []))))]
            budget.spend(len(output.traceback[0]))
            kept.append(output)
        elif kind in ("display_data", "execute_result"):
            kept += _display(output, budget)
    return kept


def _display(output: Any, budget: _Budget) -> list:
    """A rich output with only the types and sizes shown, then a note on what was left out
    (its own output, as only one type of an output is shown)."""
    data, notes = {}, []
    for kind in KEPT_TYPES:
        value = output.get("data", {}).get(kind)
        if value is None:
            continue
        value = "".join(value) if isinstance(value, list) else str(value)
        problem = _unshown(kind, value)
        if problem:
            notes.append(problem)
        else:
            data[kind] = value if kind.startswith("image/") else _cut(value)
    budget.spend(sum(len(v) for v in data.values()))
    output.data, output.metadata = data, {}
    return ([output] if data else []) + ([_note("\n".join(notes))] if notes else [])


def _unshown(kind: str, value: str) -> str | None:
    """Why an output of type ``kind`` is not shown, or None."""
    if kind.startswith("image/") and len(value) > MAX_IMAGE_CHARS:
        return (f"[a {kind} image of {len(value):,} characters is not shown: the page keeps "
                f"images of up to {MAX_IMAGE_CHARS:,}]")
    if kind in ("image/png", "image/jpeg") and not _is_base64(value):
        return f"[a {kind} image that is not base64 data is not shown]"
    if kind in ("text/html", "text/markdown") and len(value) > MAX_TEXT_CHARS:
        return (f"[a {kind} output of {len(value):,} characters is not shown: the page keeps "
                f"{MAX_TEXT_CHARS:,} per output]")
    return None


def _is_base64(value: str) -> bool:
    if not BASE64.fullmatch(value):
        return False
    try:
        base64.b64decode("".join(value.split()), validate=True)
    except (binascii.Error, ValueError):
        return False
    return True


# ----------------------------------------------------------------------------- rendering

_EXPORTERS = threading.local()


def _exporter() -> Any:
    """This thread's exporter (building one compiles nbconvert's templates: ~0.1 s)."""
    if not hasattr(_EXPORTERS, "html"):
        from nbconvert import HTMLExporter

        _EXPORTERS.html = HTMLExporter(
            template_name="basic", sanitize_html=True, exclude_anchor_links=True, log=LOG,
            filters={"clean_html": _allowlisted})
    return _EXPORTERS.html


def _export(notebook: Any) -> str:
    body, _ = _exporter().from_notebook_node(notebook)
    return _allowlisted(body)


VOID = {"br", "hr", "img", "wbr", "col"}
ALLOWED = VOID | {
    "a", "abbr", "b", "blockquote", "caption", "cite", "code", "colgroup", "dd", "del",
    "details", "dfn", "div", "dl", "dt", "em", "figcaption", "figure", "h1", "h2", "h3",
    "h4", "h5", "h6", "i", "ins", "kbd", "li", "mark", "ol", "p", "pre", "q", "s", "samp",
    "small", "span", "strong", "sub", "summary", "sup", "table", "tbody", "td", "tfoot", "th",
    "thead", "tr", "tt", "u", "ul", "var"}
"""The tags the page keeps; any other is dropped, and its text kept."""
DROPPED_WITH_CONTENT = {"script", "style", "iframe", "object", "noscript", "noembed",
                        "noframes", "frameset", "template", "svg", "math", "textarea", "title",
                        "xmp", "select", "applet", "audio", "video", "canvas", "head"}
"""Tags whose content is dropped with them: it is code, or not meant to be read as text."""
ATTRIBUTES = {"class", "id", "title", "alt", "width", "height", "colspan", "rowspan",
              "align", "start", "open", "style", "href", "src"}
IMAGE_SOURCE = re.compile(r"data:image/(?:png|jpeg|gif|svg\+xml);base64,[A-Za-z0-9+/=]*\Z")
UNSAFE_STYLE = re.compile(r"url\s*\(|image\s*\(|@import|expression|\\|/\*|&", re.I)


def _allowlisted(fragment: Any) -> str:
    """``fragment`` written out again with only :data:`ALLOWED` tags, balanced, and safe
    attributes, its text escaped and printable.

    This is the page's sanitizer, and nbconvert's ``clean_html`` filter: nbconvert's own
    policy escapes headings, paragraphs, images and tables, so every markdown cell would
    show as tags.  What it writes is canonical HTML (named tags, quoted and escaped
    attribute values, escaped text), so a browser reads it as it was read here."""
    fragment = fragment.decode() if isinstance(fragment, bytes) else str(fragment)
    writer = _Writer()
    writer.feed(fragment)
    writer.close()
    writer.out += [f"</{tag}>" for tag in reversed(writer.open)]
    return "".join(writer.out)


class _Writer(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.out: list[str] = []
        self.open: list[str] = []  # allowed elements started and not yet ended
        self.skipping = 0  # depth inside elements dropped with their content

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in DROPPED_WITH_CONTENT:
            self.skipping += 1
        elif not self.skipping and tag in ALLOWED:
            kept = "".join(f' {name}="{html.escape(printable(value.strip()))}"'
                           for name, value in attrs if _allowed(tag, name, value))
            self.out.append(f"<{tag}{kept}>")
            if tag not in VOID:
                self.open.append(tag)

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag not in DROPPED_WITH_CONTENT:
            self.handle_starttag(tag, attrs)

    def handle_endtag(self, tag: str) -> None:
        if tag in DROPPED_WITH_CONTENT:
            self.skipping = max(0, self.skipping - 1)
        elif not self.skipping and tag in self.open:
            while self.open:
                last = self.open.pop()
                self.out.append(f"</{last}>")
                if last == tag:
                    break

    def handle_data(self, data: str) -> None:
        if not self.skipping:
            self.out.append(html.escape(printable(data), quote=False))


def _allowed(tag: str, name: str, value: str | None) -> bool:
    if value is None or name not in ATTRIBUTES:
        return False
    value = value.strip()
    if name == "href":
        return tag == "a" and value.startswith("#")
    if name == "src":
        return tag == "img" and bool(IMAGE_SOURCE.match(value))
    if name == "style":
        return not UNSAFE_STYLE.search(value)
    return True
