"""Attacks on the reports: student text that is hostile where it is shown, through real
hostile hand-ins.

Each attack is a submission in tests/adversarial/ (its symbol names, exception messages or
its file name are the attack), graded by the real grader and rendered as every report, the
batch's summary, gradebook and progress lines, and Gradescope's results.json.  Submission
ids that two entries of a batch share are in tests/course/test_batch.py.
"""

import csv
import io
import json
import re
import shutil
import xml.etree.ElementTree as ElementTree
from functools import lru_cache
from html.parser import HTMLParser
from pathlib import Path

import pytest
from markdown_it import MarkdownIt

from autograder.authoring.assignment import load_assignment
from autograder.cli.progress import batch_progress
from autograder.course.batch import Batch, Progress, Row
from autograder.course.gradescope import results_json
from autograder.grading.pipeline import grade
from autograder.report.render import STYLES, render_report
from autograder.report.safetext import FORMULA_START, UNSAFE, csv_cell, printable
from conftest import ADVERSARIAL, CHROMIUM, FIXTURES, chromium_dom

ASSIGNMENT = load_assignment()
XSS = "symbol_named_img_onerror.py"
TERMINAL = "terminal_escapes_fake_score.py"
MARKDOWN = "markdown_breakout.py"
LATEX = "latex_in_symbol_names.py"
MARKUP_NAME = "<img src=x onerror=alert('name')> | pipe.py"
FORMULA_NAME = '=HYPERLINK("evil.example","Open report").py'
GRADESCOPE_NAME = '=HYPERLINK("evil.example","Open")'
GRADESCOPE_SID = "@SUM(1+1)"

HTML_TAGS = {"html", "head", "meta", "title", "style", "body", "h1", "h2", "p", "strong",
             "span", "b", "i", "a", "code", "pre", "ul", "li", "div", "section", "table",
             "tr", "th", "td", "svg", "rect", "text", "line"}
MATHML_TAGS = {"math", "mrow", "mi", "mn", "mo", "mtext", "mspace", "mfrac", "msqrt",
               "mroot", "msup", "msub", "msubsup", "mover", "munder", "mtable", "mtr", "mtd",
               "mfenced", "mstyle"}
ATTRIBUTES = {"lang", "charset", "name", "content", "http-equiv", "href", "class", "id",
              "stretchy", "fence", "symmetric", "separator",
              "style", "xmlns", "display", "mathvariant", "open", "close", "separators",
              "width", "height", "role", "aria-label", "x", "y", "x1", "y1", "x2", "y2",
              "fill", "stroke", "text-anchor"}
GRADER_SGR = re.compile(r"\x1b\[(?:%s)m" % "|".join({*STYLES.values(), "0"}))
"""The colour codes the text report itself writes; any other control is the student's."""


@lru_cache(maxsize=None)
def graded(name: str):
    return grade(ADVERSARIAL / name, ASSIGNMENT, reveal=True)


class Page(HTMLParser):
    """Every element and attribute of an HTML page, and its text."""

    def __init__(self, text: str) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[str] = []
        self.attributes: list[tuple[str, str | None]] = []
        self.text: list[str] = []
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attributes += attrs

    handle_startendtag = handle_starttag

    def handle_data(self, data):
        self.text.append(data)


def assert_no_markup_from_students(page_text: str) -> Page:
    page = Page(page_text)
    assert set(page.tags) <= HTML_TAGS | MATHML_TAGS, set(page.tags) - HTML_TAGS - MATHML_TAGS
    names = {name for name, _ in page.attributes}
    assert names <= ATTRIBUTES, names - ATTRIBUTES
    assert not [name for name in names if name.startswith("on")]
    for name, value in page.attributes:
        if name == "href":
            assert value.startswith(("#", "reports/")) and ":" not in value, value
    for math in re.findall(r"<math\b.*?</math>", page_text, re.S):
        ElementTree.fromstring(math)  # well-formed: no stray tag closed or opened
    return page


# ----------------------------------------------------------------------------- 10: HTML

def test_a_symbol_name_is_text_in_the_html_report_not_markup():
    html = render_report(graded(XSS), "html")
    page = assert_no_markup_from_students(html)
    text = "".join(page.text)
    assert "<img src=x onerror=\"document.title='pwned-img'\">" in text  # shown, as text
    assert "</mi></math><script>document.title='pwned-script'</script>" in text
    assert "Content-Security-Policy" in html and "default-src 'none'" in html


def test_mathml_keeps_sympys_own_symbols_and_a_name_written_with_entities():
    import sympy as sp

    from autograder.report.render import environment

    mathml = environment().filters["mathml"]
    out = str(mathml(sp.Symbol("&lt;") * sp.I * sp.pi + sp.Symbol("x_1\x1b")))
    tree = ElementTree.fromstring(out)
    texts = [t.text for t in tree.iter()]
    assert "&lt;" in texts  # what the student wrote, not "<"
    assert "\N{DOUBLE-STRUCK ITALIC SMALL I}" in texts and "\N{GREEK SMALL LETTER PI}" in texts
    assert "1\\x1b" in texts and "\x1b" not in out  # x_1: a subscript, made printable


# ----------------------------------------------------------------------------- 11: Markdown

MD = MarkdownIt("commonmark", {"html": True}).enable("table")
"""A renderer that passes raw HTML through, as many Markdown viewers do."""


def rendered_markdown(text: str) -> Page:
    html = MD.render(text)
    page = assert_no_markup_from_students(html.replace("<thead>", "").replace("</thead>", "")
                                          .replace("<tbody>", "").replace("</tbody>", ""))
    for table in re.findall(r"<table>.*?</table>", html, re.S):
        widths = {len(re.findall(r"<t[hd]\b", row)) for row in re.findall(r"<tr>.*?</tr>",
                                                                            table, re.S)}
        assert len(widths) == 1, table  # no cell split by a pipe, none swallowed
    return page


def test_a_message_cannot_close_its_fence_in_the_markdown_report():
    text = render_report(graded(MARKDOWN), "md")
    page = rendered_markdown(text)
    assert "script" not in page.tags and "a" not in page.tags
    fenced = re.findall(r"<pre><code>(.*?)</code></pre>", MD.render(text), re.S)
    assert any("&lt;script&gt;alert('md-fence')&lt;/script&gt;" in block and
               "javascript:alert('md-link')" in block for block in fenced)


def test_a_symbol_name_cannot_leave_its_math_or_table_cell_in_markdown():
    text = render_report(graded(MARKDOWN), "md")
    rendered_markdown(text)
    assert "<script>alert('md-cell')" not in MD.render(text)
    assert "&lt;script&gt;alert('md-cell')" in MD.render(text)


def test_a_file_name_is_text_in_the_markdown_report():
    page = rendered_markdown(render_report(graded(MARKUP_NAME), "md"))
    assert "img" not in page.tags
    assert "<img src=x onerror=alert('name')> | pipe" in "".join(page.text)


# ----------------------------------------------------------------------------- 11: LaTeX

HREF = r"\href{https://evil.example/x}{\text{CORRECT 100/100}}"
LATEX_NAMES = [HREF, "$$ \\text{CORRECT} $$", "</script><script>alert('tex')</script>",
               "```\n<b>fence</b>", "one\ntwo", "}} \\textbf{bold", "100% ~ #1 & ^_^"]
"""The names of latex_in_symbol_names.py, each to be shown as the student typed it."""
SYMPY_COMMANDS = {"left", "right", "begin", "end", "frac", "theta"}
LITERAL_COMMANDS = {"text", "backslash", "lt", "gt", "grave", "hat", "tilde"}
SHOWN = {r"\backslash{}": "\\", r"\{": "{", r"\}": "}", r"\$": "$", r"\#": "#", r"\%": "%",
         r"\&": "&", r"\_": "_", r"\hat{}": "^", r"\tilde{}": "~", r"\lt{}": "<", r"\gt{}": ">",
         r"\grave{}": "`"}
"""What each piece of literal LaTeX shows, as LaTeX defines it (MathJax and KaTeX agree)."""


def assert_latex_of_names_is_text(latex: str) -> None:
    """No student's name is LaTeX, Markdown or HTML in ``latex``: its only commands are
    sympy's and those that show a character; no $, <, >, backtick or newline is raw in it;
    its braces balance; and read as LaTeX shows it, it shows every name as typed."""
    commands = set(re.findall(r"\\([A-Za-z]+)", latex))
    assert commands <= SYMPY_COMMANDS | LITERAL_COMMANDS, commands
    assert not re.search(r"(?<!\\)\$", latex) and not set("<>`\n") & set(latex)
    depth = 0
    for brace in re.sub(r"\\[{}]", "", latex):
        depth += {"{": 1, "}": -1}.get(brace, 0)
        assert depth >= 0, latex
    assert depth == 0
    text = re.sub(r"\\text\{([^\\{}]*)\}", r"\1", latex)
    text = re.sub("|".join(map(re.escape, SHOWN)), lambda m: SHOWN[m.group()], text)
    for name in LATEX_NAMES:
        assert name.replace("\n", "\\n") in text, name


def test_a_symbol_name_is_literal_text_in_the_markdown_reports_latex():
    text = render_report(graded(LATEX), "md")
    blocks = re.findall(r"```math\n(.*?)\n```", text, re.S)
    assert "```" not in blocks[0]  # the student's answer, before the expected ones
    assert_latex_of_names_is_text(blocks[0])
    assert r"\theta_{1} + x_{2}" in blocks[0] and r"\frac{2 \left(kb + kc\right)}{link^{2}}" \
        in blocks[0]  # ordinary names print as sympy prints them
    page = rendered_markdown(text)
    assert not {"b", "script", "a"} & set(page.tags)


def test_a_symbol_name_is_literal_text_in_the_json_answer_and_the_text_feedback():
    report = graded(LATEX)
    q1 = json.loads(render_report(report, "json"))["questions"][0]
    assert_latex_of_names_is_text(q1["answer"])
    assert r"\theta_{1} + x_{2}" in q1["answer"]
    # the text feedback and report show the name as the student wrote it, as no LaTeX
    text = render_report(report, "text")
    for feedback in (q1["feedback"], text):
        assert f"(yours: {HREF};" in feedback and r"\backslash" not in feedback
    assert "got theta_1 + x2" in text
    assert not [line for line in text.splitlines() if line.startswith(("two", "<b>"))]


def test_latex_keeps_ordinary_names_as_sympy_prints_them():
    import sympy as sp

    from autograder.report.mathml import latex

    for name in ("kb", "theta_1", "x2", "link", "w", "alpha", "Kb_left",
                 "\N{GREEK SMALL LETTER OMEGA}"):
        assert latex(sp.Symbol(name) / 2) == sp.latex(sp.Symbol(name) / 2), name
    assert latex(sp.Symbol("k b")) == r"\text{k b}"
    assert latex(sp.Symbol("x\x1b")) == r"\text{x}\backslash{}\text{x1b}"  # made printable


# ----------------------------------------------------------------------------- 11: terminal

def test_the_terminal_report_keeps_its_colours_and_no_control_of_the_students():
    text = render_report(graded(TERMINAL), "text", color=True)
    assert GRADER_SGR.search(text)  # the report's own colours are still there
    assert not UNSAFE.search(GRADER_SGR.sub("", text)), repr(UNSAFE.findall(GRADER_SGR.sub("", text)))
    assert "\\x1b[2J\\x1b[H" in text and "\\u202e" in text and "got \\r\\x9b2J" in text
    assert [line for line in text.splitlines() if line.startswith("Score:")] == \
        ["Score: \x1b[1m10 / 100\x1b[0m (Q5 is a bonus: its points add to the score, not to "
         "the maximum)"]


def no_unsafe_strings(value) -> bool:
    if isinstance(value, str):
        return not UNSAFE.search(value)
    if isinstance(value, dict):
        return all(map(no_unsafe_strings, [*value, *value.values()]))
    if isinstance(value, list):
        return all(map(no_unsafe_strings, value))
    return True


def test_the_json_report_and_results_json_carry_the_same_text_printable():
    report = graded(TERMINAL)
    text = render_report(report, "json")
    assert not UNSAFE.search(text) and no_unsafe_strings(json.loads(text))
    results = results_json(report, ASSIGNMENT)
    assert no_unsafe_strings(results) and results["output_format"] == "text"
    assert "\\x1b[32;1m100 / 100" in results["output"]
    feedback = json.loads(render_report(report.student_view(), "json"))["questions"][0]
    assert all(line in results["tests"][0]["output"]
               for line in feedback["feedback"].splitlines())


def test_the_progress_lines_show_names_as_text(capsys):
    row = Row("evil[/]\x1b[2J\u202e", "x", 0.0, 100.0, "error", errors=["a.py: [bold]\x1b[8m"])
    for interactive in (False, True):
        with batch_progress(interactive=interactive) as show:
            show(Progress(1, renamed=["2 entries are named '\x1b]0;x\x07'"]), None)
            show(Progress(1, done=1, failed=1), row)
    out = capsys.readouterr()
    shown = out.out + out.err
    assert "\x1b[2J" not in shown and "\u202e" not in shown and "\x1b]0;" not in shown
    assert "evil[/]\\x1b[2J\\u202e" in shown and "[bold]\\x1b[8m" in shown


# ----------------------------------------------------------------------------- a whole batch

@pytest.fixture(scope="module")
def hostile_batch(tmp_path_factory):
    folder = tmp_path_factory.mktemp("class")
    out = tmp_path_factory.mktemp("out")
    for name in (XSS, TERMINAL, MARKDOWN, MARKUP_NAME, FORMULA_NAME):
        shutil.copy(ADVERSARIAL / name, folder / name)
    (folder / "submission_9").mkdir()
    shutil.copy(FIXTURES / "mistakes" / "one_finger.py", folder / "submission_9" / "Kb.py")
    (folder / "submission_metadata.yml").write_text(
        f"submission_9:\n  :submitters:\n  - :name: '{GRADESCOPE_NAME}'\n"
        f"    :sid: '{GRADESCOPE_SID}'\n", encoding="utf-8")
    Batch(folder, out, ASSIGNMENT, jobs=2).run()
    return out


def test_the_batch_summary_and_reports_make_no_markup(hostile_batch):
    html = (hostile_batch / "summary.html").read_text(encoding="utf-8")
    page = assert_no_markup_from_students(html)
    assert "<img src=x onerror=alert('name')> | pipe" in "".join(page.text)
    assert "reports/%3Cimg%20src%3Dx%20onerror%3Dalert%28%27name%27%29%3E%20%7C%20pipe.html" \
        in html
    assert "Content-Security-Policy" in html
    for report in (hostile_batch / "reports").glob("*.html"):
        assert_no_markup_from_students(report.read_text(encoding="utf-8"))
    for markdown in [hostile_batch / "summary.md", *(hostile_batch / "reports").glob("*.md")]:
        page = rendered_markdown(markdown.read_text(encoding="utf-8"))
        assert not {"img", "script", "a"} & set(page.tags), markdown


def test_no_gradebook_cell_is_a_formula_and_scores_stay_numbers(hostile_batch):
    rows = list(csv.reader(io.StringIO(
        (hostile_batch / "gradebook.csv").read_text(encoding="utf-8"))))
    header, body = rows[0], rows[1:]
    for row in body:
        for column, cell in zip(header, row):
            assert not cell.startswith(FORMULA_START), (column, cell)
            if column in ("total", "max") or column.endswith(" score"):
                float(cell)
    by_id = {row[0]: dict(zip(header, row)) for row in body}
    formula = "'" + Path(FORMULA_NAME).stem
    assert by_id[formula]["student"] == formula and by_id[formula]["total"] == "20"
    assert by_id["submission_9"]["student"] == f"'{GRADESCOPE_NAME} ({GRADESCOPE_SID})"


def test_a_csv_cell_is_quoted_only_when_it_is_text_that_could_start_a_formula():
    assert [csv_cell(v) for v in (-3.0, 20, 2.5, "-3", "+1", "@x", "\tx", "\r=1", "\uff1d1",
                                  "alice", "a=b")] == \
        ["-3", "20", "2.5", "'-3", "'+1", "'@x", "'\tx", "\\x0d=1", "'\uff1d1", "alice", "a=b"]


def test_every_csv_is_written_by_the_one_writer():
    import autograder

    writers = [p.name for p in Path(autograder.__file__).parent.rglob("*.py")
               if re.search(r"csv\.(writer|DictWriter)\b|^from csv import",
                            p.read_text(encoding="utf-8"), re.M)]
    assert writers == ["safetext.py"]  # rosters are read with csv elsewhere, never written


def test_printable_is_idempotent_and_keeps_tabs_newlines_and_letters():
    text = "Übung\tα\n\x1b[2J\x9b\u202e\u2066\r\n\x00\x7f"
    once = printable(text)
    assert once == "Übung\tα\n\\x1b[2J\\x9b\\u202e\\u2066\n\\x00\\x7f"
    assert printable(once) == once


# ----------------------------------------------------------------------------- a browser

@pytest.mark.skipif(not CHROMIUM, reason="no headless Chromium on this machine")
def test_chromium_runs_no_student_script_in_the_report(tmp_path):
    """The payloads set document.title when they run; Chromium's DOM after load says."""
    page = tmp_path / "report.html"
    page.write_text(render_report(graded(XSS), "html"), encoding="utf-8")
    dom = chromium_dom(page, tmp_path / "profile")
    assert "pwned" not in re.search(r"<title>(.*?)</title>", dom, re.S).group(1)
    assert "<img src" not in dom and "<script>document" not in dom
