"""The HTML pages' maths reads like a textbook, and each verdict has one colour in every page.

The Chromium test lays a real report out and measures it; it is skipped where no
``chromium`` is on PATH.
"""

import html
import json
import re
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree
from xml.dom.minidom import parseString

import pytest
import sympy as sp

from autograder.assignment import load_assignment
from autograder.batch import Row, summarise
from autograder.pipeline import grade
from autograder.render import VERDICT_COLOURS, _mathml, _xml, render, render_report
from autograder.run import RunError
from autograder.score import Report
from conftest import FIXTURES

MINUS = "\N{MINUS SIGN}"
HOSTILE = "<script>alert(1)</script>&\""
a, b = sp.symbols("a b")


def tree(value) -> ElementTree.Element:
    return ElementTree.fromstring(str(_mathml(value)))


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
    out = str(_mathml(sp.Matrix([[-name, name - 1], [1, -2]])))
    assert "<script" not in out and "&lt;script&gt;" in out
    root = ElementTree.fromstring(out)  # well-formed: the name opened and closed nothing
    assert [e.text for e in elements(root, "mi")] == [HOSTILE, HOSTILE]
    assert elements(root, "mo")[0].get("stretchy") == "true"


ASSIGNMENT = load_assignment()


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


@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs chromium on PATH")
def test_in_chromium_the_brackets_span_all_six_rows_and_the_rows_are_even(tmp_path):
    page = render_report(grade(FIXTURES / "mistakes" / "one_finger.py", ASSIGNMENT,
                               reveal=True), "html")
    page = re.sub(r'<meta http-equiv="Content-Security-Policy"[^>]*>', "", page)
    (tmp_path / "report.html").write_text(page.replace("</body>", LAYOUT + "</body>"))
    dom = subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu",
                          "--dump-dom", (tmp_path / "report.html").as_uri()],
                         capture_output=True, text=True, timeout=120).stdout
    found = json.loads(html.unescape(re.search(r'data-layout="([^"]*)"', dom).group(1)))
    six = [m for m in found if len(m["rows"]) == 6]
    assert six, found
    for matrix in six:
        assert len(matrix["brackets"]) == 2
        assert all(h >= 0.98 * matrix["table"] for h in matrix["brackets"]), matrix
        assert max(matrix["rows"]) - min(matrix["rows"]) < 1, matrix  # one row pitch
