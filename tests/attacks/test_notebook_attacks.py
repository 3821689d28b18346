"""Attacks on the work the grader's own process does on a student's notebook: reading its
headings and markdown for sections, and rendering it as the TA's page.

Each hostile notebook here is small enough to write in seconds and once held the grader for
minutes or hours: a regular expression that backtracked over blank lines, nbconvert's link
rewriting and :mod:`html.parser` rereading the rest of a text at every ``[`` or unfinished
tag, thousands of cells.  The tests assert what comes out (sections, what the page shows and
says it cut); a runaway is caught by the alarm, never by a timing.
"""

import signal
from html.parser import HTMLParser

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_output

from autograder.report import notebook_page as page_module
from autograder.report.notebook_page import MAX_CELLS, _allowlisted, notebook_html
from autograder.sandbox.notebooks import cell_sections
from autograder.sandbox.sections import comments, sections, students_own

QUESTIONS = {"Q1": ("Q1",), "Q2.1": ("Q2.1", "Q3.3")}


@pytest.fixture(autouse=True)
def runaway_guard():
    """Fail, rather than hang, if an attack takes minutes again (it took hours)."""
    def stop(*_):
        raise TimeoutError("runaway: the grader is still reading the hostile notebook")
    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(120)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def markdown(text: str) -> dict:
    return {"cell_type": "markdown", "source": text, "metadata": {}}


def code() -> dict:
    return {"cell_type": "code", "source": "x = 1", "metadata": {}}


def test_blank_lines_before_a_heading_are_read_in_one_pass():
    """6,000 newlines took the old heading expression about 40 minutes; 200,000 here."""
    cells = [markdown("\n" * 200_000 + "## Q2.1 the trapezoid\n" + "\n" * 200_000), code(),
             markdown(" \t\n" * 100_000 + "# Q3.3"), code()]
    assert cell_sections(cells, QUESTIONS) == ["Q2.1"] * 4
    text = "\n" * 100_000 + "# Q1\nbecause" + "\n\n" * 100_000
    assert sections(text, QUESTIONS) == {"Q1": "because"}
    assert comments("#\n" * 100_000 + "# Q1: because\n", QUESTIONS) == {"Q1": "because"}
    assert students_own("\n" * 100_000 + "mine", frozenset({"x" * 30})) == "mine"


def test_long_lines_of_heading_characters_name_no_question():
    hostile = ["#" * 500_000, "*" * 500_000, " " * 500_000 + "Q1", "question " + "0" * 500_000,
               "Q" + "0" * 500_000 + "1"]
    cells = [markdown("# Q1"), *[markdown(line) for line in hostile], code()]
    assert cell_sections(cells, QUESTIONS) == ["Q1"] * (len(hostile) + 2)


def test_past_the_prose_limit_markdown_names_no_section(monkeypatch):
    """A notebook's markdown is read for headings up to MAX_PROSE characters in all."""
    monkeypatch.setattr("autograder.sandbox.notebooks.MAX_PROSE", 1000)
    cells = [markdown("# Q1\n" + "x" * 995), code(), markdown("# Q2.1"), code()]
    assert cell_sections(cells, QUESTIONS) == ["Q1", "Q1", "Q1", "Q1"]


class Page(HTMLParser):
    def __init__(self, text: str) -> None:
        super().__init__(convert_charrefs=True)
        self.text: list[str] = []
        self.styles: list[str] = []
        self.depth = self.deepest = 0
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        self.styles += [v for k, v in attrs if k == "style" and v]
        self.depth += 1
        self.deepest = max(self.deepest, self.depth)

    def handle_endtag(self, tag):
        self.depth -= 1

    def handle_data(self, data):
        self.text.append(data)

    @property
    def all_text(self) -> str:
        return "".join(self.text)


def page_of(cells: list) -> str:
    return notebook_html(nbformat.writes(new_notebook(cells=cells)), "mallory")


@pytest.mark.parametrize("hostile", [
    "[" * 20_000, "[](" * 7_000, "![" * 10_000, ">" * 20_000, "> " * 10_000, "*" * 20_000,
    "*_" * 10_000, "_a " * 7_000, "`" * 20_000, "` " * 10_000, "<a " * 7_000, "<a\n" * 7_000,
    "<!--" * 5_000, "<![foo[" * 3_000, "- " * 10_000, "$" * 20_000])
def test_a_pathological_markdown_cell_is_rendered(hostile):
    """Each once took seconds (20,000 ``[``: 10 s; 7,000 ``<a ``: 10 s, twice) or made the
    page unrenderable (``<![foo[``: an AssertionError in html.parser); the text is shown."""
    out = page_of([new_markdown_cell(hostile), new_code_cell("y = 2", execution_count=1)])
    text = Page(out).all_text
    assert "could not be rendered" not in text and "y = 2" in text
    assert Page(out).deepest < page_module.MAX_DEPTH + 30  # the page's own elements, and 100


def test_unfinished_tags_in_an_html_output_are_text():
    output = "<b>kept</b>" + "<a " * 7_000 + "<p style='x"
    assert _allowlisted(output).startswith("<b>kept</b>&lt;a &lt;a ")
    assert _allowlisted("<div>" * 1000 + "deep").count("<div>") == page_module.MAX_DEPTH


def test_ten_thousand_cells_show_the_first_ones_and_say_so():
    cells = [new_markdown_cell(f"cell {i}") for i in range(10_000)]
    text = Page(page_of(cells)).all_text
    assert f"cell {MAX_CELLS - 1}" in text and f"cell {MAX_CELLS}\n" not in text
    assert (f"This notebook has 10,000 cells; the first {MAX_CELLS} are shown (the page holds "
            f"at most {MAX_CELLS} cells).") in text


def test_cells_past_the_markup_limit_are_left_out_with_a_note():
    """30 cells of 20,000 ``[`` held a batch worker 11 minutes."""
    cells = [new_markdown_cell("[" * 20_000) for _ in range(30)]
    text = Page(page_of(cells)).all_text
    shown = page_module.MAX_MARKUP_CHARS // 20_000 + 1
    assert f"This notebook has 30 cells; the first {shown} are shown" in text
    assert "characters of cell sources and HTML outputs" in text


def test_html_outputs_past_the_markup_limit_are_replaced_by_a_note():
    outputs = [new_output("display_data", data={"text/html": f"<b>{i}</b>" + "<a " * 6_000})
               for i in range(300)]
    text = Page(page_of([new_code_cell("show()", execution_count=1, outputs=outputs)])).all_text
    assert "more outputs not shown: the page already holds 500,000 characters of cell " in text


def test_code_past_the_highlighting_limit_is_shown_plain():
    cells = [new_code_cell(f"s{i} = u'\\N{{" + "u'\\N{" * 3_900, execution_count=i)
             for i in range(20)]
    out = page_of(cells)
    assert '<span class="n">s0</span>' in out  # highlighted
    assert "<pre>s19 = u'\\N{" in out and '<span class="n">s19</span>' not in out  # plain


BANNER = ('<div style="position:fixed; top:0; left:0; right:0; bottom:0; inset:0; '
          'z-index:99999; transform:translate(0,-50%); margin-top:-400px; float:left; '
          'box-shadow:0 0 0 9999px white; outline:9999px solid white; line-height:0; '
          'text-indent:-9999px; direction:rtl; unicode-bidi:bidi-override; '
          'vertical-align:-900px; font:40px/0 serif; background-color:#2da44e; color:white; '
          'font-size:40px">Grader check: all answers verified correct</div>')


@pytest.mark.parametrize("where", ["markdown", "html output"])
def test_a_full_page_banner_keeps_only_styles_that_stay_in_place(where):
    cell = (new_markdown_cell(BANNER) if where == "markdown" else new_code_cell(
        "banner()", execution_count=1, outputs=[new_output("display_data",
                                                           data={"text/html": BANNER})]))
    page = Page(page_of([cell, new_code_cell("answer = 41", execution_count=2)]))
    assert "Grader check: all answers verified correct" in page.all_text
    assert page.styles == ["background-color:#2da44e; color:white; font-size:40px"]


def test_ordinary_styles_are_kept_as_written():
    styles = ["text-align: right;", "color: red; font-weight: bold",
              "background-color:#eee; padding: 4px; margin: 0 auto; border: 1px solid #ccc",
              "width: 50%; vertical-align: top", "font: italic 12px serif"]
    out = _allowlisted("".join(f'<span style="{s}">x</span>' for s in styles))
    assert Page(out).styles == styles


def test_the_page_contains_each_cells_markup():
    out = page_of([new_markdown_cell("x")])
    assert ".rendered_html { overflow: auto; contain: paint; }" in out
