"""The HTML pages' maths reads like a textbook, their tables are tables, and each verdict has
one colour in every page.

The Chromium test lays a real report out and measures it; it is skipped where no
``chromium`` is on PATH.
"""

import html
import json
import re
import xml.etree.ElementTree as ElementTree
from xml.dom.minidom import parseString

import pytest
import sympy as sp

from autograder.authoring.assignment import load_assignment
from autograder.course.gradebook import Row, summarise
from autograder.grading.pipeline import grade
from autograder.judging.kinds import BUILTIN
from autograder.report.model import Report
from autograder.report.mathml import _xml, mathml
from autograder.report.render import VERDICT_COLOURS, environment, render, render_report
from autograder.sandbox import RunError
from conftest import CHROMIUM, FIXTURES, chromium_dom

MINUS = "\N{MINUS SIGN}"
HOSTILE = "<script>alert(1)</script>&\""
a, b = sp.symbols("a b")


def tree(value) -> ElementTree.Element:
    return ElementTree.fromstring(str(mathml(value)))


def local(element: ElementTree.Element) -> str:
    return element.tag.rsplit("}", 1)[-1]


def elements(root: ElementTree.Element, tag: str) -> list[ElementTree.Element]:
    return [e for e in root.iter() if local(e) == tag]


def test_every_minus_operator_is_a_true_minus_and_an_identifier_keeps_its_hyphen():
    root = tree(sp.Matrix([[a - b, -a], [sp.Integer(-1), sp.Float(-1.5) * b],
                           [sp.Symbol("x-y") - 1, sp.Rational(-1, 2)]]))
    operators = [e.text for e in elements(root, "mo")]
    assert operators.count(MINUS) == 6 and "-" not in operators
    assert not [e.text for e in elements(root, "mn") if "-" in e.text]  # -1 is − and 1
    assert [e.text for e in elements(root, "mi") if "-" in e.text] == ["x-y"]


def fences(root: ElementTree.Element) -> list[list[ElementTree.Element]]:
    """The children of each row around a table."""
    return [list(row) for row in elements(root, "mrow")
            if any(local(c) == "mtable" for c in row)]


def test_matrix_brackets_are_stretchy_fences_around_the_mtable():
    rows = fences(tree(sp.Matrix(6, 6, lambda i, j: a ** i / (1 + b) ** j)))
    assert len(rows) == 1
    first, *middle, last = rows[0]
    assert [local(c) for c in middle] == ["mtable"]
    for bracket, text in ((first, "["), (last, "]")):
        assert local(bracket) == "mo" and bracket.text == text
        assert bracket.get("stretchy") == "true" and bracket.get("fence") == "true"


def test_an_older_sympys_mfenced_becomes_stretchy_brackets_with_a_true_minus():
    node = parseString('<mfenced open="[" close="]"><mtable><mtr><mtd><mn>-1</mn></mtd>'
                       "</mtr></mtable></mfenced>").documentElement
    row = ElementTree.fromstring(_xml(node))
    assert local(row) == "mrow" and [local(c) for c in row] == ["mo", "mtable", "mo"]
    assert [row[0].get("stretchy"), row[-1].get("stretchy")] == ["true", "true"]
    assert [e.text for e in row.iter("mo")] == ["[", MINUS, "]"]


def test_a_hostile_symbol_name_is_still_escaped_in_a_matrix_with_minus_signs():
    name = sp.Symbol(HOSTILE)
    out = str(mathml(sp.Matrix([[-name, name - 1], [1, -2]])))
    assert "<script" not in out and "&lt;script&gt;" in out
    root = ElementTree.fromstring(out)  # well-formed: the name opened and closed nothing
    assert [e.text for e in elements(root, "mi")] == [HOSTILE, HOSTILE]
    assert elements(root, "mo")[0].get("stretchy") == "true"


def shown(value, kind: str) -> str:
    """The HTML of ``value`` as an answer of the built-in kind named ``kind``."""
    template = environment().from_string(
        '{% from "report/value.html.j2" import shown %}{{ shown(value, tabular) }}')
    return template.render(value=value, tabular=BUILTIN[kind].tabular)


def test_a_table_answer_with_a_header_renders_as_a_table_with_escaped_cells():
    out = shown([["fingers", "<b>2x2</b>", "3x3"], [2, 5, -2], [3, HOSTILE, 10]], "table")
    table = ElementTree.fromstring(out.strip())
    assert local(table) == "table" and table.get("class") == "cells"
    assert [c.tag for c in table[0]] == ["th", "th", "th"]
    assert [c.text for c in table[0]] == ["fingers", "<b>2x2</b>", "3x3"]
    assert [[c.text for c in row] for row in table[1:]] == [["2", "5", f"{MINUS}2"],
                                                            ["3", HOSTILE, "10"]]
    assert "<b>" not in out and "<script>" not in out
    assert shown([[1, 2], [3]], "table").startswith("<code>")  # ragged: not a table
    assert "<math" in shown(sp.Matrix([[1, 2]]), "matrix")  # other kinds: maths as before


ASSIGNMENT = load_assignment()


def test_the_q5_table_answer_and_its_expected_value_are_tables_in_the_report(tmp_path):
    script = tmp_path / "wrong_table.py"
    script.write_text("c_table = [[4 * k - n * n for n in range(2, 7)] for k in range(2, 6)]\n")
    page = render_report(grade(script, ASSIGNMENT, reveal=True), "html")
    section = page[page.index('<section id="Q5">'):]
    section = section[:section.index("</section>")]
    tables = re.findall(r'<table class="cells">.*?</table>', section, re.S)
    assert len(tables) == 2  # the answer and the revealed expected value
    answer, expected = ([[html.unescape(c) for c in re.findall(r"<td>(.*?)</td>", row)]
                         for row in re.findall(r"<tr>(.*?)</tr>", t, re.S)] for t in tables)
    assert answer[0] == ["4", f"{MINUS}1", f"{MINUS}8", f"{MINUS}17", f"{MINUS}28"]
    assert expected[0] == ["5", "2", f"{MINUS}2", f"{MINUS}7", f"{MINUS}13"]
    assert len(answer) == len(expected) == 4
    assert "[[" not in section


def report_colours(page: str) -> dict[str, str]:
    style = page[page.index("<style>"):page.index("</style>")]
    return dict(re.findall(r"\.([a-z-]+) \{ background: (#[0-9a-f]{6}); \}", style))


def test_both_templates_use_the_one_palette_and_error_is_not_incorrect():
    error = RunError("broken.py", "syntax", "invalid syntax")
    report = render_report(Report("broken", "Week 3", (), (error,), (), False), "html")
    assert report_colours(report) == VERDICT_COLOURS
    assert '<span class="badge error">syntax</span>' in report
    row = Row("broken", "Student", 0.0, 100.0, "error",
              {q.id: {"score": 0.0, "verdict": "error", "mistakes": []}
               for q in ASSIGNMENT.questions}, ["broken.py: invalid syntax"])
    summary = render("batch/summary.html.j2", **summarise([row], ASSIGNMENT))
    cells = set(re.findall(r'<td style="color: (#[0-9a-f]{6})">error</td>', summary))
    assert cells == {VERDICT_COLOURS["error"]}
    legend = dict((v, c) for c, v in re.findall(r'<i style="background: (#[0-9a-f]{6})"></i>'
                                                 r"([a-z-]+)</span>", summary))
    assert legend == VERDICT_COLOURS
    assert VERDICT_COLOURS["error"] != VERDICT_COLOURS["incorrect"]


LAYOUT = """<script>
addEventListener("load", () => {
  const found = [...document.querySelectorAll("mtable")].map(table => {
    const mos = [...table.parentElement.children].filter(e => e.localName == "mo");
    return {table: table.getBoundingClientRect().height,
            brackets: mos.map(mo => mo.getBoundingClientRect().height),
            rows: [...table.children].map(row => row.getBoundingClientRect().height)};
  });
  document.body.setAttribute("data-layout", JSON.stringify(found));
});
</script>"""
"""Measures each matrix as laid out; the report's own page runs no script (its CSP), so a
copy without the CSP carries this."""


@pytest.mark.skipif(not CHROMIUM, reason="no headless Chromium on this machine")
def test_in_chromium_the_brackets_span_all_six_rows_and_the_rows_are_even(tmp_path, revealed):
    page = render_report(revealed("one_finger.py"), "html")
    page = re.sub(r'<meta http-equiv="Content-Security-Policy"[^>]*>', "", page)
    (tmp_path / "report.html").write_text(page.replace("</body>", LAYOUT + "</body>"))
    dom = chromium_dom(tmp_path / "report.html", tmp_path / "profile")
    found = json.loads(html.unescape(re.search(r'data-layout="([^"]*)"', dom).group(1)))
    six = [m for m in found if len(m["rows"]) == 6]
    assert six, found
    for matrix in six:
        assert len(matrix["brackets"]) == 2
        assert all(h >= 0.98 * matrix["table"] for h in matrix["brackets"]), matrix
        assert max(matrix["rows"]) - min(matrix["rows"]) < 1, matrix  # one row pitch


def test_a_multi_letter_name_is_italic_like_a_one_letter_one_and_a_function_upright(revealed):
    kb, link, w = sp.symbols("kb link w")
    root = tree(sp.sin(kb) * w / link**2 + sp.Symbol("theta_1"))
    variants = {mi.text: mi.get("mathvariant") for mi in elements(root, "mi")}
    assert variants["kb"] == variants["link"] == "italic"
    assert variants["w"] is None and variants["sin"] is None  # MathML's own: italic, upright
    page = render_report(revealed("kq_for_joints.py"), "html")
    assert 'mi[mathvariant="italic"] { font-style: italic; }' in page  # for MathML Core


def report_section(page: str, qid: str) -> str:
    return re.search(rf'<section id="{qid}">.*?</section>', page, re.S).group()


def test_a_syntax_errors_line_of_code_is_code_under_its_message_in_html_and_markdown(revealed):
    report = revealed("erin_unfinished.py")
    items = re.findall(r"<li>(.*?)</li>", report_section(render_report(report, "html"), "Q1"),
                       re.S)
    assert items[-1] == ("erin_unfinished.py, line 3: syntax: &#39;(&#39; was never closed"
                         '<pre class="code"><code>Kbtotal = sp.Matrix([[1, 0], [0, 1]]'
                         "</code></pre>")
    markdown = render_report(report, "md")
    assert ("- erin\\_unfinished.py, line 3: syntax: '(' was never closed\n\n  ```python\n"
            "  Kbtotal = sp.Matrix([[1, 0], [0, 1]]\n  ```\n") in markdown


def test_a_mistakes_detail_follows_its_code_in_html_as_in_markdown(revealed):
    report = revealed("kq_for_joints.py")
    items = re.findall(r"<li[^>]*>(.*?)</li>", report_section(render_report(report, "html"),
                                                              "Q2"), re.S)
    code = items.index("<code>symbol-substitution</code> A symbol stands where another "
                       "belongs (for example kq used for the joint springs, which are ka).")
    assert items[code + 1] == "(kq stands where ka belongs)"
    markdown = render_report(report, "md")
    assert markdown.index("\\[symbol-substitution\\]") < markdown.index(
        "(kq stands where ka belongs)")


def test_badges_and_points_do_not_wrap_and_table_maths_is_left_aligned(revealed):
    page = render_report(revealed("kq_for_joints.py"), "html")
    style = re.search(r"<style>(.*?)</style>", page, re.S).group(1)
    assert re.search(r"\.badge \{[^}]*white-space: nowrap", style)
    assert "td.points { white-space: nowrap; }" in style
    assert "td > math { display: inline math; }" in style  # block maths is centred
    assert re.findall(r'<td class="points">0 / 20</td>', page)
    assert re.search(r"<td><math [^>]*display=\"block\"", page)  # Got and Expected cells


def test_the_expected_answer_is_shown_with_the_special_case_it_was_compared_in(tmp_path):
    sample = FIXTURES.parent.parent / "assignment" / "week3" / "samples" / \
        "dave_paper_notation.py"
    wrong = tmp_path / "dave_paper_notation.py"  # unit links (link = 1), and Kb doubled
    wrong.write_text(sample.read_text(encoding="utf-8") + "\nKb = 2 * Kb\n", encoding="utf-8")
    report = grade(wrong, ASSIGNMENT, reveal=True)
    q1 = report.questions[0]
    assert q1.verdict != "correct" and "the special case link = 1" in q1.feedback
    assert "link" not in {s.name for s in q1.parts[0].expected.free_symbols}
    expected = render_report(report, "md").split("Expected:")[1].split("```")[1]
    assert "link" not in expected and "kb" in expected
    assert "link" not in report_section(render_report(report, "html"), "Q1").split(
        "Expected")[-1]


LOOKS = """<script>
addEventListener("load", () => {
  const lines = e => { const r = document.createRange(); r.selectNodeContents(e);
                       return new Set([...r.getClientRects()].map(c => Math.round(c.top))).size; };
  const found = {
    badges: [...document.querySelectorAll("td .badge")].map(lines),
    points: [...document.querySelectorAll("td.points")].map(lines),
    offsets: [...document.querySelectorAll("td > math")].map(m =>
      m.getBoundingClientRect().left - m.parentElement.getBoundingClientRect().left),
    italic: [...document.querySelectorAll("mi")].filter(mi => mi.textContent == "link")
      .map(mi => getComputedStyle(mi).fontStyle)};
  document.body.setAttribute("data-looks", JSON.stringify(found));
});
</script>"""
"""What a TA sees: each badge and score on one line, the maths of a table cell at its left
edge, and ``link`` in italics."""


@pytest.mark.skipif(not CHROMIUM, reason="no headless Chromium on this machine")
def test_in_chromium_badges_and_scores_keep_to_one_line_and_cell_maths_starts_left(
        tmp_path, revealed):
    page = render_report(revealed("kq_for_joints.py"), "html")
    page = re.sub(r'<meta http-equiv="Content-Security-Policy"[^>]*>', "", page)
    page = page.replace('<td><span class="badge missing">missing</span></td>',
                        '<td><span class="badge needs-review">needs-review</span></td>', 1)
    assert "badge needs-review" in page  # the longest verdict, in the table's narrow column
    (tmp_path / "report.html").write_text(page.replace("</body>", LOOKS + "</body>"))
    dom = chromium_dom(tmp_path / "report.html", tmp_path / "profile")
    found = json.loads(html.unescape(re.search(r'data-looks="([^"]*)"', dom).group(1)))
    assert found["badges"] and set(found["badges"]) == {1}, found
    assert found["points"] and set(found["points"]) == {1}, found
    assert found["offsets"] and max(found["offsets"]) < 20, found  # the cell's padding
    assert found["italic"] and set(found["italic"]) == {"italic"}, found


def test_within_printing_once_each_value_is_printed_once_and_no_other_gets_its_print(
        monkeypatch):
    from autograder.report import mathml as printers

    shown = []
    real = printers._LatexPrinter.doprint
    monkeypatch.setattr(printers._LatexPrinter, "doprint",
                        lambda self, value: shown.append(value) or real(self, value))
    floats, whole = sp.Matrix([[1.0, b]]), sp.Matrix([[1, b]])  # equal to sympy, not alike
    with printers.printing_once():
        with printers.printing_once():  # (a nested one is the outer one's)
            first = printers.latex(floats)
        again, other = printers.latex(floats), printers.latex(whole)
    assert len(shown) == 2 and first == again and "1.0" in first and "1.0" not in other
    printers.latex(floats)  # and outside it, printed afresh
    assert len(shown) == 3
