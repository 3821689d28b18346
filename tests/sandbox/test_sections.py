"""Where a hand-in's prose names its questions (autograder/sandbox/sections.py): headings in
any of the course's spellings, sections of write-ups, labelled comments; line by line."""

import nbformat

from autograder.sandbox.notebooks import cell_sections
from autograder.sandbox.sections import comments, label, script_sections, sections

QUESTIONS = {q: (q,) for q in ("Q1", "Q1.1", "Q1.2", "Q1.3", "Q2", "Q2.1", "Q4r")}


def test_a_question_is_named_in_the_ways_students_write_it():
    for text in ("Q1.1", "q1.1:", "Q 1.1", "Question 1.1", "question  1.1 the linear mapping",
                 "Q01.1)", "Problem 1.1 — the linear mapping", "Task 1.1", "1.1)", "1.1: 1.12"):
        assert label("Q1.1").match(text), text
    for text in ("Q1.10", "Q11.1", "Q1", "Quest 1.1", "1.1 N is the force", "1.10)", "11.1)"):
        assert not label("Q1.1").match(text), text
    assert not label("Q1").match("Q1.2") and label("Q1").match("Q1: the right finger")
    assert not label("Q1").match("1) compute Kb")  # an item of a list, not question 1


def test_a_question_named_where_a_line_of_prose_wraps_does_not_start_a_section():
    text = ("## Q1.3\nWith omegay = 0 the path is no circle; my second plot shows the line of\n"
            "Q2.1 beside the circle.\n\nQ2.1 the straight line\n\n**Q1.1** 1.12\nQ1.2: 1.0\n")
    assert sections(text, QUESTIONS) == {
        "Q1.3": "With omegay = 0 the path is no circle; my second plot shows the line of\n"
                "Q2.1 beside the circle.",
        "Q2.1": "the straight line", "Q1.1": "1.12", "Q1.2": "1.0"}


def test_a_write_ups_sections_are_the_text_under_each_questions_heading():
    text = ("# My write-up\nintro\n\n## Q1.1\nfint = 1.12\n\n### Question 1.3\nThe min rule...\n"
            "more.\n\n```python\n# Q2.1 inside code is code\nx = 1\n```\n**Q2.1** mu > 1.0\n")
    assert sections(text, QUESTIONS) == {"Q1.1": "fint = 1.12",
                                         "Q1.3": "The min rule...\nmore.",
                                         "Q2.1": "mu > 1.0"}


def test_a_scripts_comment_block_labelled_with_a_question_is_its_text():
    source = ("x = 1\n# Q1.3: because it\n# is safer\ny = 2\n# not labelled\n#Q2.1 short\nz = 3\n"
              "# q1, q2 = symbols('q1 q2')\n# q1.subs(x, 0)\n")
    assert comments(source, QUESTIONS) == {"Q1.3": "because it\nis safer", "Q2.1": "short"}


def test_a_scripts_lines_lie_in_the_section_its_comments_name():
    source = ("import sympy\n# Q1.1: the linear mapping\nfint = 1.12\n# q1 = 0.3\n"
              "fint = 0.9\n# ## Q3: the trapezoid\nn = 3\n# Question 2.1\r\nmu = 1.0\r"
              "mu = 1.1\n")
    assert script_sections(source, QUESTIONS) == [
        None, "Q1.1", "Q1.1", "Q1.1", "Q1.1", None, None, "Q2.1", "Q2.1", "Q2.1", "Q2.1"]


def test_a_comment_about_the_questions_is_no_heading_of_them():
    source = "# Q1 with numeric angles, Q4r as a string,\n# Q2 as a table\nKb = 1\n# Q2\nK = 2\n"
    assert script_sections(source, QUESTIONS) == [None, None, None, "Q2", "Q2", "Q2"]


def test_a_percent_format_script_is_read_as_the_notebook_it_is():
    # its markdown cells and cell titles name questions; the comments of its code do not
    source = ("# %% [markdown]\n# ## Q2.1\n# the line\n# %%\nn = 3\n# Q2.1 was a line; now "
              "Q1.1:\nomega = 1\n# %% Q1.2 the min rule\nfint = 1.0\n# %% [md]\n# Q1.3: why\n"
              "# %%\n\n# Q1.1: a title in the code cell's first comment\nfint = 2.0\n")
    assert script_sections(source, QUESTIONS) == [
        None, "Q2.1", "Q2.1", "Q2.1", "Q2.1", "Q2.1", "Q2.1", "Q1.2", "Q1.2", "Q1.2", "Q1.3",
        "Q1.3", "Q1.3", "Q1.1", "Q1.1", "Q1.1"]


def test_headings_are_read_line_by_line_whatever_the_blank_lines():
    # A cell of thousands of blank lines (a regular expression over the whole cell once
    # took minutes on this) is read in one pass; so is a write-up made of them.
    blank = "\n" * 20_000 + "   \n" * 20_000
    cells = [nbformat.v4.new_markdown_cell(blank + "## Q2"), nbformat.v4.new_code_cell("x")]
    assert cell_sections(cells, QUESTIONS) == ["Q2", "Q2"]
    assert sections(blank + "## Q4r\nr = w\n" + "[" * 50_000, QUESTIONS)["Q4r"].startswith(
        "r = w")


def test_a_value_or_figure_is_in_the_section_of_the_line_the_run_names_if_the_script_has_it():
    # the line numbers come through the run's channel, which student code can write to
    import base64

    from autograder.sandbox.inside import codec
    from autograder.sandbox.results import PNG, Decoder, figures

    lines = ["Q1.1", "Q1.1", "Q1.2"]
    tree = codec.encode(1.12)
    sent = [{"name": "fint", "tree": tree, "line": line} for line in (3, 1, 10**30, -1, "2")]
    values, _ = Decoder("a.py").decode(sent + [{"name": "mu", "tree": tree}], lines=lines)
    assert [v.section for v in values] == ["Q1.2", "Q1.1", None, None, None, None]
    png = base64.b64encode(PNG + b"plot").decode()
    drawn = figures("a.py", [png, png, png], lines=lines, shown=[2, None])
    assert [f.section for f in drawn] == ["Q1.1", None, None]
    assert [f.section for f in figures("a.py", [png], lines=lines, shown={"x": 1})] == [None]


def test_a_scripts_headings_are_read_in_the_encoding_python_reads_it_in():
    from autograder.sandbox.submission import python_text

    bom = "\ufeff# %% [markdown]\n# ## Q1.1\n# %%\nfint = 1.12\n".encode("utf-8")
    assert script_sections(python_text(bom), QUESTIONS) == [None] + ["Q1.1"] * 4
    cp1252 = "# -*- coding: cp1252 -*-\n# Q1.1 – two fingers\nfint = 1.12\n".encode("cp1252")
    assert script_sections(python_text(cp1252), QUESTIONS) == [None, "Q1.1", "Q1.1", "Q1.1"]
    assert python_text(b"# -*- coding: punycode -*-\nx = 1\n").endswith("x = 1\n")  # not read so
