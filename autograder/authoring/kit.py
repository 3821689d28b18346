"""The student kit: ``graspgrade check`` for students, with a sealed key and no answers.

``graspgrade kit --out DIR`` writes one wheel.  It holds what ``check`` runs -- the sandbox,
binding, the judge, the student's report and its templates -- and the assignment's toml
with its sealed key (:mod:`autograder.authoring.keybuilder`) beside it.  It holds no
reference module, no
sample, no master, no answer cache and none of the modules that compute or print answers;
:data:`MODULES` lists what it does hold, and the tests install it alone to prove it is enough.
"""

from __future__ import annotations

import json
import re
import tomllib
from importlib import import_module
from pathlib import Path
from typing import Any

from autograder import __version__
from autograder.authoring import wheel
from autograder.authoring.assignment import Assignment, AssignmentError
from autograder.authoring.catalogue import load_catalogue
from autograder.authoring.keybuilder import build_key
from autograder.storage import write_atomically

MODULES = ("__init__.py", "budget.py", "storage.py", "authoring/__init__.py",
           "authoring/assignment.py", "authoring/references.py", "cli/__init__.py",
           "cli/__main__.py", "cli/main.py", "cli/common.py", "cli/grading.py",
           "course/__init__.py", "course/overrides.py", "grading/*.py", "judging/*.py",
           "judging/kinds/*.py", "report/__init__.py", "report/failures.py", "report/mathml.py",
           "report/model.py",
           "report/render.py", "report/safetext.py", "sandbox/*.py", "sandbox/inside/*.py")
"""The grader's own files the kit carries, as patterns under ``autograder/``."""
TEMPLATES = ("report",)
REQUIRES = ("sympy>=1.12", "click>=8.1", "jinja2>=3.1", "nbformat>=5.9", "nbclient>=0.9",
            "ipykernel>=6.25", "pypdf>=4")
"""What the kit needs installed: the notebooks' kernel and the PDF reader of write-ups, but
no HTML, Markdown or progress; and what the assignment lets student code import
([environment] packages)."""


def distribution(assignment: Assignment) -> str:
    return "graspgrade-kit-" + re.sub(r"[^A-Za-z0-9]+", "-", assignment.id).strip("-").lower()


def kit_wheel(assignment: Assignment) -> str:
    """The file name of ``assignment``'s kit, as students install it."""
    return wheel.wheel_name(distribution(assignment), __version__)


def kit_files(assignment: Assignment, key: dict) -> dict[str, bytes]:
    """Every file of the kit, by its path in site-packages."""
    files: dict[str, bytes] = {}
    grader = Path(import_module("autograder").__file__).parent
    for pattern in MODULES:
        for path in sorted(grader.glob(pattern)):
            files[f"autograder/{path.relative_to(grader).as_posix()}"] = path.read_bytes()
    templates = Path(import_module("templates").__file__).parent
    files["templates/__init__.py"] = (templates / "__init__.py").read_bytes()
    for folder in TEMPLATES:
        for path in sorted((templates / folder).glob("*.j2")):
            files[f"templates/{folder}/{path.name}"] = path.read_bytes()
    data = import_module("assignment")
    source = Path(data.__file__).read_text(encoding="utf-8")
    for line, kit in ((f"DEFAULT = {json.dumps(data.DEFAULT)}\n",
                       f"DEFAULT = {json.dumps(assignment.id)}\n"),
                      ("KIT = False", "KIT = True")):
        if line not in source:
            raise RuntimeError(f"assignment/__init__.py no longer says {line.strip()!r}")
        source = source.replace(line, kit, 1)
    files["assignment/__init__.py"] = source.encode()
    folder = f"assignment/{assignment.id}"
    files[f"{folder}/assignment.toml"] = without_rubrics(assignment.source.read_text(
        encoding="utf-8")).encode()
    beside = [m for m in assignment.kinds.values() if m.endswith(".py")]  # its own kinds
    for name in [*beside, *assignment.environment.files]:  # and the course's files
        files[f"{folder}/{name}"] = (assignment.source.parent / name).read_bytes()
    files[f"{folder}/{data.KEY}"] = json.dumps(key, separators=(",", ":")).encode()
    return files


RUBRIC = re.compile(r'[ \t]*rubric[ \t]*=[ \t]*"(?:[^"\\\n]|\\.)*"[ \t]*(?:#[^\n]*)?\n?')
"""A rubric on a line of its own, a one-line basic string (a comment may follow)."""


def without_rubrics(text: str) -> str:
    """An assignment.toml as the kit carries it: without the rubrics of written answers,
    which are for course staff.  Only rubrics written on one line of their own can be taken
    out; anything else is refused, and the result must read as the toml did, less them."""
    kept = RUBRIC.sub("", text)
    try:
        same = _stripped(tomllib.loads(text)) == tomllib.loads(kept)
    except tomllib.TOMLDecodeError:
        same = False
    if not same:
        raise AssignmentError("a rubric in assignment.toml is not on a line of its own as one "
                       "\"...\" string, so the kit cannot leave it out; write it so")
    return kept


def _stripped(data: Any) -> Any:
    """``data`` with every table's ``rubric`` key removed."""
    if isinstance(data, dict):
        return {k: _stripped(v) for k, v in data.items() if k != "rubric"}
    if isinstance(data, list):
        return [_stripped(v) for v in data]
    return data


def _metadata(assignment: Assignment) -> str:
    lines = ["Metadata-Version: 2.1", f"Name: {distribution(assignment)}",
             f"Version: {__version__}",
             f"Summary: graspgrade check for {json.dumps(assignment.title or assignment.id)}"
             " (the student kit: a self-check that carries no answers)",
             "Requires-Python: >=3.11",
             *(f"Requires-Dist: {r}" for r in (*REQUIRES, *assignment.environment.requirements))]
    return "\n".join(lines) + "\n"


def build_kit(out: Path, assignment: Assignment) -> Path:
    """Write the kit's wheel for ``assignment`` into the folder ``out``; returns its path."""
    key = build_key(assignment, load_catalogue(assignment))
    data = wheel.build(distribution(assignment), __version__, kit_files(assignment, key),
                       _metadata(assignment),
                       "[console_scripts]\ngraspgrade = autograder.cli.main:entry\n")
    path = out / kit_wheel(assignment)
    write_atomically(path, data)
    return path
