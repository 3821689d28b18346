"""The executed notebook as HTML for TAs: the student's outputs shown, nothing of theirs run or
loaded, sizes bounded, and a page (never an exception) for what is no notebook."""

import base64
import json
from html.parser import HTMLParser

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from autograder.report import notebook_page as module
from autograder.report.notebook_page import MAX_TEXT_CHARS, notebook_html
from conftest import CHROMIUM, FIXTURES, chromium_dom

PNG = base64.b64encode(b"\x89PNG\r\n\x1a\n" + bytes(40)).decode()
SVG = ('<svg xmlns="http://www.w3.org/2000/svg" onload="alert(\'svg\')"><script>alert("svg")'
       '</script><image href="https://evil.example/svg.png"/></svg>')
HOSTILE_MARKDOWN = """# Q1 answer

Some *text* with <script>alert('md')</script> and <img src="x" onerror="alert('img')">,
<iframe src="https://evil.example/frame"></iframe>, [a link](javascript:alert('link')),
![tracker](https://evil.example/pixel.png), <a href="http://evil.example/" onclick="alert(1)">x</a>
<div style="background: url(https://evil.example/bg.png)">styled</div>
<object data="https://evil.example/o.swf"></object><embed src="https://evil.example/e.swf">
<link rel="stylesheet" href="https://evil.example/s.css"><base href="https://evil.example/">
<form action="https://evil.example/f"><input name="q"></form>
<svg><script>alert('inline svg')</script></svg>
"""
HOSTILE_HTML = ('<b>bold</b><script>alert("html")</script><iframe srcdoc="<script>alert(2)'
                '</script>"></iframe><p onmouseover="alert(3)">hover</p>'
                '<a href="javascript:alert(4)">js</a><img src="https://evil.example/i.png">'
                '<style>body { background: url(https://evil.example/b.png) }</style>')


def hostile_notebook() -> str:
    cells = [
        new_markdown_cell(HOSTILE_MARKDOWN),
        new_code_cell("print('Kb[0, 0] =', 2 * 21)", execution_count=1, outputs=[
            new_output("stream", name="stdout", text="Kb[0, 0] = 42\n")]),
        new_code_cell("display(...)", execution_count=2, outputs=[
            new_output("display_data", data={"text/html": HOSTILE_HTML, "text/plain": "x"}),
            new_output("display_data", data={"application/javascript": "alert('js output')",
                                             "text/plain": "<IPython.Javascript>"}),
            new_output("display_data", data={"text/html": "<b>isolated</b>"},
                       metadata={"text/html": {"isolated": True}}),
            new_output("display_data", data={"image/svg+xml": SVG}),
            new_output("display_data", data={"image/png": PNG},
                       metadata={"filenames": {"image/png": "../../secret.png"}}),
            new_output("display_data", data={"application/vnd.jupyter.widget-view+json": {
                "model_id": "m", "version_major": 2, "version_minor": 0}}),
            new_output("execute_result", data={"text/plain": "Matrix([[2*kb]])"},
                       execution_count=2)]),
        new_code_cell("1/0", execution_count=3, outputs=[
            new_output("error", ename="ZeroDivisionError", evalue="division by zero",
                       traceback=["\x1b[0;31mZeroDivisionError\x1b[0m: division by zero"])]),
    ]
    notebook = new_notebook(cells=cells, metadata={
        "language_info": {"name": "<script>alert('lang')</script>"},
        "widgets": {"application/vnd.jupyter.widget-state+json": {"state": {}}}})
    return nbformat.writes(notebook)


class Page(HTMLParser):
    """Tags with their attributes, the text, and the first element of <head>."""

    def __init__(self, text: str) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.text: list[str] = []
        self.first_in_head: tuple[str, dict] | None = None
        self._in_head = False
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if self._in_head and self.first_in_head is None:
            self.first_in_head = (tag, dict(attrs))
        self._in_head = self._in_head or tag == "head"

    handle_startendtag = handle_starttag

    def handle_data(self, data):
        self.text.append(data)

    @property
    def all_text(self) -> str:
        return "".join(self.text)


@pytest.fixture(scope="module")
def page() -> str:
    return notebook_html(hostile_notebook(), "alice <b>& co</b>")


def test_the_students_printed_value_and_results_appear(page):
    text = Page(page).all_text
    assert "Kb[0, 0] = 42" in text and "Matrix([[2*kb]])" in text
    assert "ZeroDivisionError: division by zero" in text
    assert "Q1 answer" in text and "hover" in text and "bold" in text
    assert "h1" in {tag for tag, _ in Page(page).tags}  # markdown is markup, not shown tags
    assert "alice <b>& co</b>" in text and "<b>&" not in page  # the title is text


def test_a_real_executed_notebook_shows_its_outputs():
    report = grade(FIXTURES / "notebooks" / "sections_reuse_names.ipynb", load_assignment())
    executed = next(run.executed for run in report.runs if run.executed)
    page = notebook_html(executed, "sections_reuse_names")
    text = Page(page).all_text
    assert "Out[2]:" in text and "\\frac{2 kc}{link^{2}}" in text  # Kbtotal, shown as TeX
    assert "h2" in {tag for tag, _ in Page(page).tags} and "Q1 Direct stiffness" in text


def test_scripts_handlers_iframes_and_javascript_links_are_gone(page):
    tags = Page(page).tags
    names = {tag for tag, _ in tags}
    assert not names & {"script", "iframe", "object", "embed", "svg", "style", "link", "base",
                        "form", "input", "frame", "meta"} - {"style", "meta"}
    assert [tag for tag, _ in tags].count("style") == 1  # the page's own stylesheet
    assert all(attrs.get("http-equiv") or attrs.get("charset") or attrs.get("name")
               for tag, attrs in tags if tag == "meta")
    attributes = [(name, value or "") for _, attrs in tags for name, value in attrs.items()]
    assert not [name for name, _ in attributes if name.startswith("on") or name == "srcdoc"]
    assert not [value for _, value in attributes if "javascript:" in value.lower()]
    assert "alert" not in "".join(value for _, value in attributes)
    assert "js output" not in page and "inline svg" not in page


def test_the_content_security_policy_is_the_first_thing_in_head(page):
    tag, attrs = Page(page).first_in_head
    assert tag == "meta" and attrs["http-equiv"] == "Content-Security-Policy"
    policy = [d.strip() for d in attrs["content"].split(";")]
    assert "default-src 'none'" in policy and "img-src data:" in policy
    assert not [d for d in policy if d.startswith("script-src")]


def test_no_source_or_link_refers_to_the_network(page):
    tags = Page(page).tags
    sources = [attrs["src"] for _, attrs in tags if "src" in attrs]
    links = [attrs["href"] for _, attrs in tags if "href" in attrs]
    assert sources and all(s.startswith("data:image/") for s in sources)  # the PNG and SVG
    assert all(h.startswith("#") for h in links)
    styles = [attrs["style"] for _, attrs in tags if "style" in attrs]
    assert not [s for s in styles if "url(" in s]
    assert "secret.png" not in page
    for scheme in ("http://", "https://"):
        assert not [v for _, attrs in tags for v in attrs.values() if v and scheme in v]


@pytest.mark.parametrize("executed", [
    "not json at all", "[1, 2, 3]", json.dumps({"cells": 5}),
    json.dumps({"nbformat": 4, "nbformat_minor": 5, "metadata": {},
                "cells": [{"cell_type": "<script>alert('reason')</script>", "source": "",
                           "metadata": {}}]}),
    "", None])
@pytest.mark.filterwarnings("ignore:Cell is missing an id field")  # nbformat's, to developers
def test_malformed_input_gives_a_page_that_says_so(executed):
    out = notebook_html(executed, "bob")
    page = Page(out)
    assert "could not be rendered" in page.all_text
    assert page.first_in_head[1].get("http-equiv") == "Content-Security-Policy"
    assert "script" not in {tag for tag, _ in page.tags}
    assert "<script>alert" not in out  # a reason quoting the notebook is escaped


def test_a_huge_output_is_cut_with_a_visible_note():
    notebook = new_notebook(cells=[new_code_cell("print('x' * 10**6)", execution_count=1,
                                                 outputs=[new_output("stream", name="stdout",
                                                                     text="x" * 10**6)])])
    out = notebook_html(nbformat.writes(notebook), "carol")
    text = Page(out).all_text
    assert "x" * MAX_TEXT_CHARS in text and "x" * (MAX_TEXT_CHARS + 1) not in text
    assert f"{10**6 - MAX_TEXT_CHARS:,} more characters not shown" in text
    assert len(out) < 3 * MAX_TEXT_CHARS


def test_past_the_page_limit_the_outputs_are_replaced_by_a_note(monkeypatch):
    monkeypatch.setattr(module, "MAX_PAGE_CHARS", 5000)
    outputs = [new_output("stream", name="stdout", text=f"line {i} " * 300) for i in range(10)]
    notebook = new_notebook(cells=[new_code_cell("...", execution_count=1, outputs=outputs)])
    text = Page(notebook_html(nbformat.writes(notebook), "dave")).all_text
    assert "line 1 " in text and "line 9 " not in text
    assert "more outputs not shown: the page already holds 5,000 characters" in text


@pytest.mark.skipif(not CHROMIUM, reason="no headless Chromium on this machine")
def test_chromium_runs_nothing_of_the_notebook(tmp_path):
    """Payloads that would retitle the page if any ran, in markdown and in an HTML output."""
    payload = "document.title='pwned'"
    notebook = new_notebook(cells=[
        new_markdown_cell(f'<img src=x onerror="{payload}"><script>{payload}</script>'),
        new_code_cell("...", execution_count=1, outputs=[
            new_output("display_data", data={"text/html": f"<svg onload=\"{payload}\"/>"}),
            new_output("display_data", data={"application/javascript": payload})])])
    page = tmp_path / "notebook.html"
    page.write_text(notebook_html(nbformat.writes(notebook), "erin"), encoding="utf-8")
    dom = chromium_dom(page, tmp_path / "profile")
    assert "erin — executed notebook" in dom and "pwned" not in dom
