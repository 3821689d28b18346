"""Student text made harmless for each place it is shown (autograder/report/safetext.py)."""

import csv
import io

from autograder.report.safetext import (
    csv_cell,
    csv_text,
    markdown_fenced,
    markdown_inline,
    one_line,
    printable,
    printable_data,
)


def test_printable_shows_every_control_and_reordering_character_as_its_escape():
    assert printable("a\x1b[2Jb\x7f\x9b\u202eevil\u2028") == \
        "a\\x1b[2Jb\\x7f\\x9b\\u202eevil\\u2028"
    assert printable("tab\tand\nnewline stay, \r\n is a newline") == \
        "tab\tand\nnewline stay, \n is a newline"


def test_one_line_keeps_a_name_on_its_line():
    assert one_line("Ann\nScore: 100/100") == "Ann\\nScore: 100/100"


def test_printable_data_reaches_keys_and_nested_strings():
    assert printable_data({"\x1b": ["\x07", 3, ("\u202e",)]}) == \
        {"\\x1b": ["\\x07", 3, ["\\u202e"]]}


def test_markdown_inline_leaves_no_markup_link_cell_or_block_start():
    text = markdown_inline("# [CORRECT](http://x) | *100* `x` $\\pi$ <b>\nnext")
    assert text == ("\\# \\[CORRECT\\](http://x) \\| \\*100\\* \\`x\\` \\$\\\\pi\\$ "
                    "&lt;b&gt; next")
    assert markdown_inline("1. not a list").startswith("1\\.")


def test_a_fence_is_longer_than_any_run_of_backticks_inside_it():
    block = markdown_fenced("code ```` inside", "math")
    assert block.startswith("`````math\n") and block.endswith("\n`````")


def test_csv_cells_never_start_a_formula_and_numbers_stay_numbers():
    assert [csv_cell(v) for v in ("=1+1", "\uff1dSUM(A1)", "-2", -2.5, 7, "plain")] == \
        ["'=1+1", "'\uff1dSUM(A1)", "'-2", "-2.5", "7", "plain"]
    rows = list(csv.reader(io.StringIO(csv_text([["a", "b"], ['say "hi", =now', 1]]))))
    assert rows == [["a", "b"], ['say "hi", =now', "1"]]  # quoted as CSV, read back whole
