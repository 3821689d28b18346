"""The reference answers as ``graspgrade reference`` prints them."""

from __future__ import annotations

import json

import sympy as sp

from autograder.authoring.assignment import Assignment
from autograder.authoring.catalogue import Catalogue
from autograder.report.render import render


def _question_items(assignment: Assignment, expected: Catalogue) -> list[dict]:
    return [
        {
            "id": q.id,
            "title": q.title,
            "accepted": [f"{name} = {value}" for name, value in q.specialisations],
            "parts": [{"name": p.name, "title": p.title, "rubric": p.options.get("rubric"),
                       "written": p.answer_kind.textual,
                       "value": None if p.answer_kind.textual else expected.answer(q.id, p.name)}
                      for p in q.parts],
        }
        for q in assignment.questions
    ]


def reference_listing(assignment: Assignment, expected: Catalogue, fmt: str) -> str:
    """Every reference answer as ``text`` (pretty), ``latex`` or ``json``: a list of
    ``{"id", "sympy", "latex"}`` with ``parts`` by name for a question of several parts.  A
    written part has no reference answer: the text shows its rubric, the JSON null."""
    items = _question_items(assignment, expected)
    if fmt == "json":
        rows = []
        for item in items:
            values = [p["value"] for p in item["parts"] if not p["written"]]
            value = values[0] if len(values) == 1 else sp.Tuple(*values)
            row = {"id": item["id"], "sympy": str(value) if values else None,
                   "latex": sp.latex(value) if values else None}
            if len(item["parts"]) > 1:
                row["parts"] = {p["name"]: None if p["written"] else str(p["value"])
                                for p in item["parts"]}
            rows.append(row)
        return json.dumps(rows, indent=2, ensure_ascii=False) + "\n"
    template = {"text": "reference/answers.txt.j2", "latex": "reference/answers.tex.j2"}[fmt]
    return render(template, title=assignment.title, items=items)
