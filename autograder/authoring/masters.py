"""Masters: the percent-format files a handout is built from, and handout.toml, which says
what is built from them.

A master is a percent-format Python file (``# %%`` starts a code cell, ``# %% [markdown]`` a
markdown cell) with two kinds of blocks: ``# BEGIN SOLUTION`` … ``# END SOLUTION`` is kept
only in the solution, ``# BEGIN STARTER`` … ``# END STARTER`` only in the starter.  The
grader reads them too: the starters' prose is the course's (:func:`course_text`), which a
hand-in made from them still holds.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from autograder.authoring.assignment import Assignment, AssignmentError
from autograder.sandbox import heading_text, normal_form


BLOCKS = {"SOLUTION", "STARTER"}
VERSIONS = {"starter": "STARTER", "solution": "SOLUTION"}


class HandoutError(AssignmentError):
    """A master or handout.toml is malformed, or what it generates fails the self-test (an
    assignment's handout is part of it: every command that reads it says so alike)."""


@dataclass(frozen=True)
class HandoutSpec:
    """What handout.toml says: the masters, the handout's text, and what the self-test
    expects of the generated files."""

    masters: Path
    scripts: tuple[str, ...]
    notebook: str
    notebook_parts: tuple[str, ...]
    texts: dict[str, str]  # each question's text, by id
    introduction: str = ""  # Markdown, before the file table
    files: tuple[tuple[str, str], ...] = ()  # (file, what it does now), for the table
    script_questions: tuple[str, ...] | None = None  # the questions the scripts answer
    starter_mistakes: dict[str, tuple[str, ...]] = field(default_factory=dict)


def default_masters(assignment: Assignment) -> Path:
    """The masters of an assignment: the handout/ folder beside its assignment.toml."""
    return assignment.source.parent / "handout"


SPEC_KEYS = {"scripts", "notebook", "notebook_parts", "questions", "introduction", "files",
             "expect"}


def _file_name(name: object) -> bool:
    """A plain file name: no folder, so nothing is written outside the handout's folder."""
    return isinstance(name, str) and bool(name) and Path(name).name == name \
        and name not in (".", "..")


def load_spec(masters: Path) -> HandoutSpec:
    where = masters / "handout.toml"
    try:
        data = tomllib.loads(where.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise HandoutError(f"{where} is unusable: {exc}") from None
    unknown = sorted(set(data) - SPEC_KEYS)
    if unknown:
        raise HandoutError(f"{where}: unknown keys {', '.join(unknown)} (it takes "
                           f"{', '.join(sorted(SPEC_KEYS))})")
    expect = data.get("expect", {})
    if not isinstance(expect, dict) or set(expect) - {"scripts", "starter"}:
        raise HandoutError(f"{where}: [expect] takes scripts and starter only")
    for key in ("scripts", "notebook_parts"):
        if not (isinstance(data.get(key), list) and all(_file_name(n) for n in data[key])):
            raise HandoutError(f"{where}: '{key}' must be a list of file names beside it")
    if not (isinstance(data.get("notebook"), str) and _file_name(data["notebook"])
            and data["notebook"].endswith(".ipynb")):
        raise HandoutError(f"{where}: 'notebook' must be the notebook's file name, such as "
                           "homework.ipynb")
    texts = data.get("questions", {})
    if not isinstance(texts, dict) or not all(isinstance(v, str) for v in texts.values()):
        raise HandoutError(f"{where}: [questions] gives each question's text as a string")
    try:
        spec = HandoutSpec(
            masters, tuple(data["scripts"]), data["notebook"], tuple(data["notebook_parts"]),
            {k: v.strip() for k, v in data.get("questions", {}).items()},
            data.get("introduction", "").strip(),
            tuple((f["name"], f["does"]) for f in data.get("files", [])),
            tuple(expect["scripts"]) if "scripts" in expect else None,
            {q: tuple(codes) for q, codes in expect.get("starter", {}).items()})
    except (KeyError, TypeError, AttributeError) as exc:
        raise HandoutError(f"{where} is unusable: missing or malformed {exc}") from None
    for name in {*spec.scripts, *spec.notebook_parts}:
        if not (masters / name).is_file():
            raise HandoutError(f"master {name} is missing from {masters}")
    return spec


def resolve(text: str, version: str, name: str) -> str:
    """The ``version`` ("starter" or "solution") of a master's text, markers removed."""
    keep = VERSIONS[version]
    out: list[str] = []
    inside: tuple[str, int] | None = None
    for number, line in enumerate(text.splitlines(keepends=True), start=1):
        marker = line.strip()
        if marker.startswith("# BEGIN ") and marker[8:] in BLOCKS:
            if inside:
                raise HandoutError(f"{name}:{number}: '{marker}' inside the {inside[0]} block "
                                   f"opened at line {inside[1]}")
            inside = (marker[8:], number)
            continue
        if marker.startswith("# END ") and marker[6:] in BLOCKS:
            if not inside or inside[0] != marker[6:]:
                raise HandoutError(f"{name}:{number}: '{marker}' closes no open block")
            inside = None
            continue
        if inside is None or inside[0] == keep:
            out.append(line)
    if inside:
        raise HandoutError(f"{name}:{inside[1]}: the {inside[0]} block is never closed")
    return "".join(out)


def course_text(assignment: Assignment) -> list[str]:
    """The handout's own prose, in normal form (:func:`autograder.sandbox.sections.normal_form`):
    the question texts and introduction of handout.toml and every comment and markdown line
    of the starters, none of the solutions'.  A hand-in made from the handout still holds
    it; the grader does not take it for the student's answer.  Empty without a handout."""
    masters = default_masters(assignment)
    if not (masters / "handout.toml").is_file():
        return []
    spec = load_spec(masters)
    lines = [line for text in (spec.introduction, *spec.texts.values())
             for line in text.splitlines()]
    for name in dict.fromkeys((*spec.scripts, *spec.notebook_parts)):
        starter = resolve((masters / name).read_text(encoding="utf-8"), "starter", name)
        lines += [line.strip().lstrip("#") for line in starter.splitlines()
                  if line.strip().startswith("#") and not line.startswith("# %%")]
    # a heading's text as a hand-in holds it once its question's label is read off
    lines += [heading_text(line)[label.end():] for line in lines
              if (label := LABEL.match(heading_text(line)))]
    return sorted({form for line in lines if (form := normal_form(line))})


LABEL = re.compile(r"(?:q|question|exercise|problem)[ \t]{0,3}[\d.]+[a-z]?[ \t]*[:.)\-–—]*",
                   re.I)
"""A question's label at the start of a heading (``Q7.3:``, ``Question 8.1)``)."""


def percent_cells(text: str) -> list[tuple[str, str]]:
    """Split percent-format source into (kind, source) cells."""
    cells: list[tuple[str, list[str]]] = [("code", [])]
    for line in text.splitlines():
        if line.startswith("# %%"):
            cells.append(("markdown" if "[markdown]" in line else "code", []))
        elif cells[-1][0] == "markdown":
            cells[-1][1].append(line[2:] if line.startswith("# ") else line.lstrip("#"))
        else:
            cells[-1][1].append(line)
    return [(kind, "\n".join(lines).strip("\n")) for kind, lines in cells
            if "\n".join(lines).strip()]
