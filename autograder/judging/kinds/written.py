"""An answer in words (why one rule is better than another, what a path looks like): found
in the hand-in's prose and read by a person, with the text shown.

Where it is found, in this order: the markdown cells under the question's heading in a
notebook; the section of a Markdown write-up, or of a PDF's text, whose heading names the
question (``## Q2.1``, ``Question 2.1``); a script's comment block labelled with the
question's id (``# Q2.1: ...``).  Such a part needs no reference function.

Field: ``rubric``, a line the TA is shown beside the text (never the student).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from autograder.judging.kinds.base import Context, Kind, KindError, Outcome, Part

MAX_RUBRIC = 2000


class Written(Kind):
    name, noun, fields = "written", "answer", ("rubric",)
    textual, needs_reference = True, False

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        rubric = table.get("rubric", "")
        if not isinstance(rubric, str) or len(rubric) > MAX_RUBRIC:
            raise KindError(f"'rubric' must be one line of text for the TA (at most "
                            f"{MAX_RUBRIC} characters)")
        return {"rubric": rubric}

    def coerce(self, value: Any, part: Part) -> Any:
        return value.strip() if isinstance(value, str) and value.strip() else None

    def wanted(self, answer: Any, part: Part) -> str:
        return ("a written answer (a notebook's markdown under the question's heading, a "
                "write-up's section, or a comment labelled with the question)")

    def _read(self, part: Part) -> Outcome:
        rubric = part.options.get("rubric")
        return Outcome(None, staff=(f"rubric: {rubric}",) if rubric else ())

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        return self._read(part)

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> dict:
        return {}  # nothing to compare with: the kit says a person will read it

    def same_sealed(self, got: Any, sealed: dict, seal: Any, context: str,
                    part: Part) -> Outcome:
        return Outcome(None)


KIND = Written()
