"""`graspgrade handout`: the students' starters and the instructor's solutions, from one
master per file (:mod:`autograder.authoring.masters`).

The scripts are the masters with their blocks resolved; the notebook is the cells of several
masters in a row.  Before anything is written, the generated files are graded as handout.toml's
``[expect]`` says: the solutions must be fully correct (the scripts for the questions they
answer, the notebook for all), and each question of the unmodified starters must be
recognised as the mistakes listed for it.

The students' folder is handed out whole (often zipped), so the solutions are never written
into it: they go into a folder of their own beside it, ``OUT-solutions/`` by default.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from autograder.authoring.assignment import Assignment
from autograder.authoring.catalogue import Catalogue, load_catalogue
from autograder.authoring.masters import (HandoutError, HandoutSpec, default_masters, load_spec,
                                          percent_cells, resolve)
from autograder.authoring.kit import build_kit, kit_wheel
from autograder.grading.pipeline import grade
from autograder.report.render import render
from autograder.sandbox import ForkServers
from autograder.storage import write_atomically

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
    with ForkServers(assignment.limits.packages, notebooks=True) as servers:
        for version in ("solution", "starter"):
            problems += _self_test(built, version, spec, assignment, expected, servers)
    return problems


def _self_test(built: Path, version: str, spec: HandoutSpec, assignment: Assignment,
               expected: Catalogue, servers: ForkServers) -> list[str]:
    """What is wrong with the ``version`` (solution or starter) of the generated files."""
    problems = []
    scripts = built / "selftest" / version
    scripts.mkdir(parents=True)
    for name in spec.scripts:
        shutil.copy(built / version / name, scripts / name)
    for label, path, wanted in (("scripts", scripts, spec.script_questions),
                                ("notebook", built / version / spec.notebook, None)):
        fork_server, kernel_server = servers.addresses()
        report = grade(path, assignment, catalogue=expected, fork_server=fork_server,
                       kernel_server=kernel_server)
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


def solutions_beside(out: Path) -> Path:
    """Where the solutions go when no folder is named: ``OUT-solutions/``, beside ``out``."""
    folder = out if out.name not in ("", "..") else out.resolve()  # ".", "a/..": no name
    if not folder.name:
        raise HandoutError(f"{out} has no folder beside it for the solutions: give "
                           "--solutions DIR")
    return folder.with_name(f"{folder.name}-solutions")


def check_apart(out: Path, solutions: Path | None) -> None:
    """Refuse to write where the students' folder ``out`` would hold solutions: the solutions
    folder inside it (or it inside the solutions folder, or the two one folder), or a
    ``solutions/`` folder that an older graspgrade wrote into it."""
    if solutions is not None:
        students, staff = out.resolve(), solutions.resolve()
        if staff == students or staff.is_relative_to(students):
            raise HandoutError(f"the solutions folder {solutions} is inside {out}, the folder "
                               "for students, who would get the solutions with it: give "
                               "--solutions a folder outside it (or no folder: "
                               f"{out}-solutions beside it)")
        if students.is_relative_to(staff):
            raise HandoutError(f"the folder for students {out} is inside the solutions folder "
                               f"{solutions}: give --solutions a folder beside it, not around "
                               "it")
    if (out / "solutions").is_dir():
        raise HandoutError(f"{out / 'solutions'} exists: graspgrade once wrote the solutions "
                           f"there, inside the folder for students. Move it out of {out} (or "
                           "delete it) and run again")


def generate(out: Path, assignment: Assignment, *, solutions: Path | None = None,
             masters: Path | None = None) -> list[Path]:
    """Build, self-test, and only then write the handout into ``out``, with the student kit
    beside it, and (when ``solutions`` names a folder, apart from ``out``) the completed
    files into ``solutions``; returns the files."""
    check_apart(out, solutions)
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
        if solutions is not None:
            sources.append((built / "solution", solutions))
        for source, target in sources:
            for file in sorted(p for p in source.iterdir() if p.is_file()):
                write_atomically(target / file.name, file.read_text(encoding="utf-8"))
                written.append(target / file.name)
            for name in assignment.environment.files:  # the course's helpers, which both use
                write_atomically(target / name, (assignment.source.parent / name).read_bytes())
                written.append(target / name)
    return written
