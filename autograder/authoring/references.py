"""Where an assignment's reference functions live, and how they are loaded.

A part's ``reference`` is ``"module:function"`` or ``"file.py:function"``.  The module is
looked for beside the assignment.toml first, then among the installed packages (the bundled
``reference.grasp.example2``):

- ``file.py`` (a path relative to the toml's folder) and a one-word module found beside the
  toml are loaded from their file, under a name of their own made from the file's path and
  content, so two assignments' ``answers.py`` never meet and an edited file is loaded
  afresh; while it loads, the toml's folder is first on the import path, so it may import
  the modules beside it by name;
- a dotted name is imported as Python does, with the toml's folder first on the path too.

Finding a module reads no code, so the loader can check every reference when the toml is
read; importing it (sympy and all) waits until the answers are computed.  The source files a
reference depends on (its module's folder, or its installed package) are what the reference
cache is keyed by, so editing any of them recomputes the answers.
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import importlib.util
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class ReferenceProblem(Exception):
    """A reference that is not there, cannot be imported, or fails when computed; the
    message says which and why."""


@dataclass(frozen=True)
class Location:
    """Where a reference's module is: a file beside the toml, or an importable module."""

    module: str  # the module name, or the file's path relative to the toml
    function: str
    file: Path | None  # the module's file, when it is beside the toml
    home: tuple[Path, ...]  # the source files it depends on


def _sources(folder: Path) -> tuple[Path, ...]:
    return tuple(sorted(p for p in folder.rglob("*.py")
                        if not any(part.startswith((".", "__pycache__")) for part in
                                   p.relative_to(folder).parts)))


def locate(spec: str, folder: Path) -> Location:
    """Where ``spec`` (``module:function``) is, for an assignment.toml in ``folder``; raises
    ReferenceProblem with the reason when there is no such module (nothing is imported)."""
    module, _, function = spec.partition(":")
    if not module or not function:
        raise ReferenceProblem(f"{spec!r} must look like 'module:function' or 'file.py:function'")
    if module.endswith(".py"):
        file = (folder / module).resolve()
        if not file.is_file():
            raise ReferenceProblem(f"there is no {module} beside {folder / 'assignment.toml'}")
        return Location(module, function, file, _sources(file.parent))
    beside = folder / f"{module}.py"
    if "." not in module and beside.is_file():
        return Location(module, function, beside.resolve(), _sources(folder))
    top = module.partition(".")[0]
    local = folder / top
    if (local / "__init__.py").is_file():
        return Location(module, function, None, _sources(local))
    found = importlib.util.find_spec(top)
    if found is None or found.origin is None and not found.submodule_search_locations:
        raise ReferenceProblem(f"no module {module!r} beside {folder / 'assignment.toml'} or "
                          "installed")
    if found.submodule_search_locations:
        home = tuple(p for place in found.submodule_search_locations
                     for p in _sources(Path(place)))
    elif found.origin and Path(found.origin).is_file():
        home = (Path(found.origin),)
    else:  # built into Python (os, sys): nothing of the assignment's to read or key by
        raise ReferenceProblem(f"{module!r} is part of Python itself, not a module of "
                               "reference answers")
    return Location(module, function, None, home)


@contextmanager
def _first_on_path(folder: Path) -> Iterator[None]:
    """``folder`` first on the import path, and the modules imported from it before (an
    older version of a helper beside the toml) forgotten, so that they load as they are."""
    inside = folder.resolve()
    for name, module in list(sys.modules.items()):
        file = getattr(module, "__file__", None)
        if file and Path(file).resolve().is_relative_to(inside):
            del sys.modules[name]
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        sys.path.remove(str(folder))


def load_module(module: str, folder: Path) -> Any:
    """The module ``module`` (a dotted name, or ``file.py`` beside the toml in ``folder``),
    imported; raises ReferenceProblem with the reason when it cannot be."""
    where = locate(f"{module}:_", folder)
    try:
        with _first_on_path(folder):
            if where.file is not None:
                return _load_file(where.file)
            return importlib.import_module(where.module)
    except ReferenceProblem:
        raise
    except Exception as exc:  # the instructor's module failed to import: say how
        raise ReferenceProblem(f"importing {where.module} failed ({type(exc).__name__}: {exc})"
                               ) from None


def resolve(spec: str, folder: Path) -> Callable[..., Any]:
    """The function ``spec`` names, imported; raises ReferenceProblem with the reason when the
    module cannot be imported, or has no such function."""
    where = locate(spec, folder)
    module = load_module(where.module, folder)
    function = getattr(module, where.function, None)
    if not callable(function):
        names = [n for n in dir(module) if not n.startswith("_")
                 and callable(getattr(module, n, None))]
        near = difflib.get_close_matches(where.function, names, n=1)
        raise ReferenceProblem(f"{where.module} has no function {where.function!r}"
                               + (f"; did you mean {near[0]!r}?" if near else ""))
    return function


def _load_file(file: Path) -> Any:
    """The module in ``file``, under a name made from its path and content."""
    text = file.read_bytes()
    name = "_graspgrade_reference_" + hashlib.sha256(str(file).encode() + b"\0" + text
                                                     ).hexdigest()[:16]
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, file)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module
