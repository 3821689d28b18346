"""Where a hand-in's prose names its questions (autograder/sandbox/sections.py): headings in
any of the course's spellings, sections of write-ups, labelled comments; line by line."""

import nbformat

from autograder.sandbox.notebooks import cell_sections
from autograder.sandbox.sections import comments, label, sections

QUESTIONS = {q: (q,) for q in ("Q1", "Q1.1", "Q1.2", "Q1.3", "Q2", "Q2.1", "Q4r")}


def test_a_question_is_named_in_the_ways_students_write_it():
    for text in ("Q1.1", "q1.1:", "Q 1.1", "Question 1.1", "question  1.1 the linear mapping",
                 "Q01.1)"):
        assert label("Q1.1").match(text), text
    for text in ("Q1.10", "Q11.1", "Q1", "Quest 1.1"):
        assert not label("Q1.1").match(text), text
    assert not label("Q1").match("Q1.2") and label("Q1").match("Q1: the right finger")


def test_a_write_ups_sections_are_the_text_under_each_questions_heading():
    text = ("# My write-up\nintro\n\n## Q1.1\nfint = 1.12\n\n### Question 1.3\nThe min rule...\n"
            "more.\n\n```python\n# Q2.1 inside code is code\nx = 1\n```\n**Q2.1** mu > 1.0\n")
    assert sections(text, QUESTIONS) == {"Q1.1": "fint = 1.12",
                                         "Q1.3": "The min rule...\nmore.",
                                         "Q2.1": "mu > 1.0"}


def test_a_scripts_comment_block_labelled_with_a_question_is_its_text():
    source = "x = 1\n# Q1.3: because it\n# is safer\ny = 2\n# not labelled\n#Q2.1 short\n"
    assert comments(source, QUESTIONS) == {"Q1.3": "because it\nis safer", "Q2.1": "short"}


def test_headings_are_read_line_by_line_whatever_the_blank_lines():
    # A cell of thousands of blank lines (a regular expression over the whole cell once
    # took minutes on this) is read in one pass; so is a write-up made of them.
    blank = "\n" * 20_000 + "   \n" * 20_000
    cells = [nbformat.v4.new_markdown_cell(blank + "## Q2"), nbformat.v4.new_code_cell("x")]
    assert cell_sections(cells, QUESTIONS) == ["Q2", "Q2"]
    assert sections(blank + "## Q4r\nr = w\n" + "[" * 50_000, QUESTIONS)["Q4r"].startswith(
        "r = w")
