"""`graspgrade handout`: the students' starters and the instructor's solutions, from one
master per file.

A master is a percent-format Python file (``# %%`` starts a code cell, ``# %% [markdown]`` a
markdown cell) with two kinds of blocks: ``# BEGIN SOLUTION`` … ``# END SOLUTION`` is kept
only in the solution, ``# BEGIN STARTER`` … ``# END STARTER`` only in the starter.  The
scripts are the masters with their blocks resolved; the notebook is the cells of several
masters in a row.  Before anything is written, the generated files are graded as handout.toml's
``[expect]`` says: the solutions must be fully correct (the scripts for the questions they
answer, the notebook for all), and each question of the unmodified starters must be
recognised as the mistakes listed for it.
"""

from __future__ import annotations

import shutil
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from autograder.authoring.assignment import Assignment
from autograder.authoring.catalogue import load_catalogue
from autograder.authoring.kit import build_kit, kit_wheel
from autograder.grading.pipeline import grade
from autograder.report.render import render
from autograder.storage import write_atomically

BLOCKS = {"SOLUTION", "STARTER"}
VERSIONS = {"starter": "STARTER", "solution": "SOLUTION"}


class HandoutError(ValueError):
    """A master is malformed, or what it generates fails the self-test."""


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


def build_notebook(spec: HandoutSpec, version: str):
    import nbformat
    from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

    cells = []
    for name in spec.notebook_parts:
        text = resolve((spec.masters / name).read_text(encoding="utf-8"), version, name)
        cells += [new_markdown_cell(src) if kind == "markdown" else new_code_cell(src)
                  for kind, src in percent_cells(text)]
    notebook = new_notebook(cells=cells, metadata={
        "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
        "language_info": {"name": "python"}})
    nbformat.validate(notebook)
    return notebook


def write_version(spec: HandoutSpec, version: str, dest: Path) -> None:
    import nbformat

    dest.mkdir(parents=True, exist_ok=True)
    for name in spec.scripts:
        text = (spec.masters / name).read_text(encoding="utf-8")
        (dest / name).write_text(resolve(text, version, name), encoding="utf-8")
    nbformat.write(build_notebook(spec, version), dest / spec.notebook)


def write_handout(spec: HandoutSpec, assignment: Assignment, dest: Path) -> None:
    from markdown_it import MarkdownIt

    missing = [q.id for q in assignment.questions if q.id not in spec.texts]
    if missing:
        raise HandoutError(f"handout.toml has no text for {', '.join(missing)}")
    markdown = render("handout/handout.md.j2", assignment=assignment, notebook=spec.notebook,
                      questions=assignment.questions, texts=spec.texts, kit=kit_wheel(assignment),
                      introduction=spec.introduction, files=spec.files)
    (dest / "handout.md").write_text(markdown, encoding="utf-8")
    body = MarkdownIt("commonmark").enable("table").render(markdown)
    (dest / "handout.html").write_text(
        render("handout/handout.html.j2", title=assignment.title, body=body), encoding="utf-8")


def self_test(built: Path, spec: HandoutSpec, assignment: Assignment) -> list[str]:
    """What is wrong with the generated files, graded as students' submissions would be."""
    expected = load_catalogue(assignment)
    problems = [f"handout.toml expects {qid}, which the assignment does not have"
                for qid in {*(spec.script_questions or ()), *spec.starter_mistakes}
                if qid not in {q.id for q in assignment.questions}]
    if problems:
        return problems
    for version in ("solution", "starter"):
        scripts = built / "selftest" / version
        scripts.mkdir(parents=True)
        for name in spec.scripts:
            shutil.copy(built / version / name, scripts / name)
        for label, path, wanted in (("scripts", scripts, spec.script_questions),
                                    ("notebook", built / version / spec.notebook, None)):
            report = grade(path, assignment, catalogue=expected)
            where = f"the {version} {label}"
            for error in report.errors:
                problems.append(f"{where}: {error.file} fails: {error.message.splitlines()[-1]}")
            questions = {q.question.id: q for q in report.questions}
            for qid, q in questions.items():
                if version == "solution":
                    # every part right, or a written one found (that is for a person)
                    done = all(p.verdict.status == "correct"
                               or p.part.answer_kind.textual and p.answer for p in q.parts)
                    if (wanted is None or qid in wanted) and not done:
                        problems.append(f"{where}: {qid} is {q.verdict}: {q.feedback}")
                    continue
                missing = [c for c in spec.starter_mistakes.get(qid, ()) if c not in q.mistakes]
                if missing:
                    problems.append(f"{where}: {qid} should be recognised as "
                                    f"{', '.join(missing)}, but is {q.verdict} "
                                    f"{list(q.mistakes)}")
    return problems


def generate(out: Path, assignment: Assignment, *, solutions: bool = False,
             masters: Path | None = None) -> list[Path]:
    """Build, self-test, and only then write the handout into ``out``, with the student kit
    beside it; returns the files."""
    spec = load_spec(masters or default_masters(assignment))
    with tempfile.TemporaryDirectory(prefix="graspgrade-handout-") as scratch:
        built = Path(scratch)
        for version in ("starter", "solution"):
            write_version(spec, version, built / version)
        write_handout(spec, assignment, built / "starter")
        problems = self_test(built, spec, assignment)
        if problems:
            raise HandoutError("the handout failed its self-test, nothing was written:\n  - "
                               + "\n  - ".join(problems))
        written = [build_kit(out, assignment)]
        sources = [(built / "starter", out)]
        if solutions:
            sources.append((built / "solution", out / "solutions"))
        for source, target in sources:
            for file in sorted(p for p in source.iterdir() if p.is_file()):
                write_atomically(target / file.name, file.read_text(encoding="utf-8"))
                written.append(target / file.name)
        for name in assignment.environment.files:  # the course's helper modules and data
            write_atomically(out / name, (assignment.source.parent / name).read_bytes())
            written.append(out / name)
    return written
