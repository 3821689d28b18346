"""A submission's executed notebook as one HTML page, for the TA who reads it beside the report.

The notebook is the student's, and so is everything in it: markdown, cell sources, outputs,
metadata.  The page is built so that opening it runs no script and loads nothing, whatever
the notebook holds:

1. the notebook is bounded and trimmed before it is rendered: each output keeps only plain
   text, HTML, Markdown, LaTeX and PNG/JPEG/SVG images (no JavaScript, widgets, PDF or
   other types), long texts are cut with a visible note, oversized images are left out, and
   past a total size the rest of the outputs are replaced by a note; at most
   :data:`MAX_CELLS` cells and :data:`MAX_MARKUP_CHARS` of sources and HTML are shown, and
   the page says at its top and bottom how many cells it left out; metadata that makes
   nbconvert write an ``<iframe>`` or a reference to a file is dropped, and the code is
   highlighted as Python whatever language the notebook claims;
2. nbconvert's :class:`~nbconvert.HTMLExporter` renders it with ``sanitize_html`` on (its
   ``clean_html`` filter runs over markdown, HTML outputs and highlighted code, and no
   JavaScript or widget output is written), with the ``basic`` template, which writes the
   cells only: none of the other templates' require.js, MathJax or Mermaid ``<script>``
   tags from CDNs (TeX shows as its source);
3. the cells' HTML is written out once more through an allowlist of tags and attributes:
   an ``href`` may only point within the page and an ``src`` only be an embedded
   ``data:image/...``, so no link or image refers to the network or to a file, a ``style``
   keeps only CSS properties that leave an element where it stands (no ``position``,
   ``z-index``, ``transform``, negative margins ...), and text is made printable as in
   every report (no control or bidi characters); the page's own CSS contains each cell's
   markdown and HTML output, so nothing of it paints over the code beside it;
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
MAX_CELLS = 500
"""Cells shown; the rest are left out, with a note (each cell costs nbconvert some 3 ms)."""
MAX_MARKUP_CHARS = 500_000
"""Characters of cell sources and HTML or Markdown outputs shown in all, what the renderers
read (Markdown, HTML, Python): the cells past it are left out, with a note."""
MAX_HIGHLIGHTED_CHARS = 100_000
"""Characters of code highlighted; code past it is shown plain (Pygments reads Python at
some 15 µs a character, and 20,000 of ``u'\\N{`` take it 1.5 s)."""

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
        notebook, cut = _bounded(_read(executed))
        body = _export(notebook)
    except Exception as problem:  # a hostile notebook may break nbformat or nbconvert anywhere
        return render("notebook/notebook.html.j2", title=title, body=None,
                      problem=_reason(problem), cut=None)
    return render("notebook/notebook.html.j2", title=title, body=Markup(body), problem=None,
                  cut=cut)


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
    """Characters of the page so far, against :data:`MAX_PAGE_CHARS`, and of markup, against
    :data:`MAX_MARKUP_CHARS`."""

    def __init__(self) -> None:
        self.used = 0
        self.markup = 0

    def spend(self, chars: int, markup: int = 0) -> None:
        self.used += chars
        self.markup += markup


def _bounded(notebook: Any) -> tuple[Any, str | None]:
    """``notebook`` trimmed to what the page shows (see the module's docstring), and what the
    page says of the cells it leaves out, if any."""
    notebook.metadata = {"language_info": {"name": "python"}}
    budget = _Budget()
    cells = notebook.cells
    for shown, cell in enumerate(cells):
        if shown == MAX_CELLS or budget.markup > MAX_MARKUP_CHARS:
            notebook.cells = cells[:shown]
            held = (f"{MAX_CELLS:,} cells" if shown == MAX_CELLS else
                    f"{MAX_MARKUP_CHARS:,} characters of cell sources and HTML outputs")
            return notebook, (f"This notebook has {len(cells):,} cells; the first {shown:,} "
                              f"are shown (the page holds at most {held}).")
        cell.source = _cut(cell.source)
        cell.metadata = {}
        cell.pop("attachments", None)
        budget.spend(len(cell.source), len(cell.source))
        if cell.cell_type == "code":
            cell.outputs = _outputs(cell.outputs, budget)
    return notebook, None


def _outputs(outputs: list, budget: _Budget) -> list:
    kept: list = []
    for index, output in enumerate(outputs):
        if budget.used > MAX_PAGE_CHARS or budget.markup > MAX_MARKUP_CHARS:
            held = (f"{MAX_PAGE_CHARS:,} characters" if budget.used > MAX_PAGE_CHARS else
                    f"{MAX_MARKUP_CHARS:,} characters of cell sources and HTML outputs")
            return kept + [_note(f"[{len(outputs) - index:,} more outputs not shown: the page "
                                 f"already holds {held}]")]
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
    budget.spend(sum(len(v) for v in data.values()),
                 sum(len(data.get(kind, "")) for kind in ("text/html", "text/markdown")))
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
            filters={"clean_html": _allowlisted, "strip_files_prefix": _as_written,
                     "highlight_code": _Highlighter()})
    return _EXPORTERS.html


class _Highlighter:
    """nbconvert's ``highlight_code`` filter for the first :data:`MAX_HIGHLIGHTED_CHARS` of a
    page's code; past them, the code in the same block, plain."""

    def __init__(self) -> None:
        from nbconvert.filters import Highlight2HTML

        self.highlight = Highlight2HTML(pygments_lexer="python")
        self.left = MAX_HIGHLIGHTED_CHARS

    def __call__(self, source: str, language: str | None = None, metadata: Any = None) -> str:
        self.left -= len(source)
        if self.left >= 0:
            return self.highlight(source, language, metadata)
        return f'<div class="highlight"><pre>{html.escape(source, quote=False)}\n</pre></div>'


def _as_written(text: str) -> str:
    """nbconvert's ``strip_files_prefix`` filter, which rewrites links to Jupyter's
    ``files/`` on every rendered markdown cell, by a regular expression that rereads the rest
    of a line at every ``[`` (20,000 of them took 10 s): no link of the page leaves it (see
    :func:`_allowlisted`), so there is nothing to rewrite, and the text stays as written."""
    return text


def _export(notebook: Any) -> str:
    exporter = _exporter()
    exporter.filters["highlight_code"].left = MAX_HIGHLIGHTED_CHARS
    body, _ = exporter.from_notebook_node(notebook)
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
MAX_DEPTH = 100
"""Elements open inside one another that the page keeps; deeper ones are dropped, their
text kept (BeautifulSoup, which nbconvert runs over the page, takes time that grows with the
square of the depth: ``*_`` repeated 10,000 times nests 5,000 deep)."""
RAW_TEXT = {"script", "style"}
"""Tags whose content is text up to their end tag, never markup (as in a browser)."""
ATTRIBUTES = {"class", "id", "title", "alt", "width", "height", "colspan", "rowspan",
              "align", "start", "open", "style", "href", "src"}
IMAGE_SOURCE = re.compile(r"data:image/(?:png|jpeg|gif|svg\+xml);base64,[A-Za-z0-9+/=]*\Z")
UNSAFE_STYLE = re.compile(r"url\s*\(|image\s*\(|@import|expression|\\|/\*|&", re.I)
STYLE_PROPERTIES = {
    "color", "background", "background-color", "opacity", "visibility", "display",
    "font", "font-family", "font-size", "font-style", "font-variant", "font-weight",
    "text-align", "text-decoration", "text-decoration-color", "text-decoration-line",
    "text-decoration-style", "text-transform", "white-space", "word-break", "overflow-wrap",
    "word-wrap", "vertical-align", "list-style", "list-style-type", "list-style-position",
    "width", "height", "min-width", "min-height", "max-width", "max-height",
    "overflow", "overflow-x", "overflow-y", "table-layout", "caption-side", "empty-cells",
    "border-collapse", "border-spacing", "border", "border-color", "border-style",
    "border-width", "border-radius", *(f"border-{side}{part}" for side in
                                       ("top", "right", "bottom", "left")
                                       for part in ("", "-color", "-style", "-width")),
    "padding", "padding-top", "padding-right", "padding-bottom", "padding-left",
    "margin", "margin-top", "margin-right", "margin-bottom", "margin-left"}
"""The CSS properties a ``style`` attribute keeps: colours, fonts, text, sizes, borders and
spacing, which lay an element out where it stands.  Every other is dropped: ``position``,
``z-index``, ``top``/``left``/``inset``, ``transform``, ``float``, shadows and outlines
(drawn outside the box), ``line-height``, ``text-indent``, ``direction``, filters and masks
can each put a student's text over what the page shows next to it, or reorder what it says."""
VERTICAL_ALIGN = {"baseline", "sub", "super", "top", "middle", "bottom", "text-top",
                  "text-bottom"}
"""``vertical-align`` as a keyword: a length would move an inline box up or down."""
SPACING = ("margin", "padding")
"""Properties whose value may not be negative or computed: a negative margin pulls an
element over its neighbours."""
TAG = re.compile(r"""
    <(?P<start>[a-zA-Z][^\t\n\r\f />\x00]*+)
     (?P<attributes>(?:[\s/]++|(?<=['"\s/])[^\s/>][^\s/=>]*+
                       (?:\s*+=++\s*+(?:'[^']*+'|"[^"]*+"|(?!['"])[^>\s]*+))?+)*+)
     (?P<started>>?)
  | </\s*+(?P<end>[a-zA-Z][^\t\n\r\f />\x00]*+)[^>]*+(?P<ended>>?)
  | <!\[CDATA\[(?:[^\]]++|\](?!\]>))*+(?P<cdata>(?:\]\]>)?)
  | <!--(?:[^-]++|-(?!-\s*+>))*+(?P<comment>(?:--\s*+>)?)
  | <[!?/][^>]*+(?P<declaration>>?)
""", re.X)
"""Markup at a ``<``: a start tag (name, then attributes as :mod:`html.parser` reads them),
an end tag, a CDATA section, a comment, or a declaration, processing instruction or bogus
end tag.  Every quantifier is possessive, so a match reads each character once; a
construct whose closing group is empty is unfinished, and the text it read is text."""
ATTRIBUTE = re.compile(r"""(?<=['"\s/])(?P<name>[^\s/>][^\s/=>]*+)
                           (?:\s*+=++\s*+(?P<value>'[^']*+'|"[^"]*+"|(?!['"])[^>\s]*+))?+""",
                       re.X)


def _allowlisted(fragment: Any) -> str:
    """``fragment`` written out again with only :data:`ALLOWED` tags, balanced, and safe
    attributes, its text escaped and printable.

    This is the page's sanitizer, and nbconvert's ``clean_html`` filter: nbconvert's own
    policy escapes headings, paragraphs, images and tables, so every markdown cell would
    show as tags.  What it writes is canonical HTML (named tags, quoted and escaped
    attribute values, escaped text), so a browser reads it as it was read here.  It reads
    ``fragment`` in one pass (see :data:`TAG`), where :mod:`html.parser` rereads the rest
    of the text at every unfinished tag: 20,000 characters of ``<a `` took it 10 s."""
    fragment = fragment.decode() if isinstance(fragment, bytes) else str(fragment)
    writer = _Writer()
    at = 0
    while at < len(fragment):
        markup = fragment.find("<", at)
        if markup < 0:
            markup = len(fragment)
        writer.text(fragment[at:markup])
        if markup == len(fragment):
            break
        at = writer.markup(fragment, markup)
    return writer.finished()


class _Writer:
    """What :func:`_allowlisted` writes: the elements open, and those being dropped."""

    def __init__(self) -> None:
        self.out: list[str] = []
        self.open: list[str] = []  # allowed elements started and not yet ended
        self.opened: dict[str, int] = {}  # how many of each are in ``open``
        self.skipping = 0  # depth inside elements dropped with their content
        self.deep: dict[str, int] = {}  # elements dropped past MAX_DEPTH, not yet ended

    def markup(self, fragment: str, at: int) -> int:
        """Write the markup at ``fragment[at]`` (a ``<``); where the text after it starts."""
        found = TAG.match(fragment, at)
        if found is None:  # a "<" that starts no markup
            self.text("<")
            return at + 1
        end = found.end()
        if found["start"] and found["started"]:
            attributes = found["attributes"]
            self.start(found["start"].lower(), attributes, attributes.endswith("/"))
            if found["start"].lower() in RAW_TEXT and not attributes.endswith("/"):
                close = re.compile(rf"</\s*+{found['start']}\s*+>", re.I).search(fragment, end)
                self.end(found["start"].lower())
                return close.end() if close else len(fragment)
        elif found["end"] and found["ended"]:
            self.end(found["end"].lower())
        elif not (found["cdata"] or found["comment"] or found["declaration"]):
            self.text(found.group())  # unfinished: as text, and read no further
        return end

    def start(self, tag: str, attributes: str, closed: bool) -> None:
        if tag in DROPPED_WITH_CONTENT:
            self.skipping += not closed
        elif not self.skipping and tag in ALLOWED:
            if len(self.open) >= MAX_DEPTH and tag not in VOID:
                self.deep[tag] = self.deep.get(tag, 0) + 1
                return
            kept = "".join(f' {name}="{html.escape(printable(value))}"'
                           for name, value in _attributes(tag, attributes))
            self.out.append(f"<{tag}{kept}>")
            if tag not in VOID:
                self.open.append(tag)
                self.opened[tag] = self.opened.get(tag, 0) + 1

    def end(self, tag: str) -> None:
        if tag in DROPPED_WITH_CONTENT:
            self.skipping = max(0, self.skipping - 1)
        elif not self.skipping and self.deep.get(tag):
            self.deep[tag] -= 1
        elif not self.skipping and self.opened.get(tag):
            while self.open:
                last = self.open.pop()
                self.opened[last] -= 1
                self.out.append(f"</{last}>")
                if last == tag:
                    break

    def text(self, data: str) -> None:
        if data and not self.skipping:
            self.out.append(html.escape(printable(html.unescape(data)), quote=False))

    def finished(self) -> str:
        self.out += [f"</{tag}>" for tag in reversed(self.open)]
        return "".join(self.out)


def _attributes(tag: str, attributes: str) -> list[tuple[str, str]]:
    """The attributes of a start tag that the page keeps, by name, values unescaped."""
    kept = []
    for found in ATTRIBUTE.finditer(attributes):
        name, value = found["name"].lower(), found["value"]
        if value is None or name not in ATTRIBUTES:
            continue
        if value[:1] in ("'", '"'):  # quoted (the closing quote is the same, by ATTRIBUTE)
            value = value[1:-1]
        value = html.unescape(value).strip()
        if name == "style":
            value = _style(value)
        if value is not None and _allowed(tag, name, value):
            kept.append((name, value))
    return kept


def _allowed(tag: str, name: str, value: str) -> bool:
    if name == "href":
        return tag == "a" and value.startswith("#")
    if name == "src":
        return tag == "img" and bool(IMAGE_SOURCE.match(value))
    return True


def _style(value: str) -> str | None:
    """A ``style`` attribute's declarations of :data:`STYLE_PROPERTIES` with harmless values
    (``value`` itself when every one is), or None when none is left."""
    if UNSAFE_STYLE.search(value):
        return None
    declarations = [d for d in value.split(";") if d.strip()]
    kept = [d.strip() for d in declarations if _harmless(*d.partition(":")[::2])]
    if len(kept) == len(declarations):
        return value
    return "; ".join(kept) or None


def _harmless(name: str, value: str) -> bool:
    name, value = name.strip().lower(), value.strip().lower()
    if name not in STYLE_PROPERTIES or not value:
        return False
    if name == "vertical-align":
        return value in VERTICAL_ALIGN
    if name == "font":
        return "/" not in value  # a line height, which may make lines overlap
    return not (name.startswith(SPACING) and ("-" in value or "(" in value))
