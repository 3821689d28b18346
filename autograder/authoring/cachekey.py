"""The key of the reference cache (:mod:`autograder.authoring.catalogue`): a hash of
everything the answers follow from.

It is read from files alone, and imports no sympy: a batch keys each submission's grading by
it, and a rerun with nothing new decides that it has nothing to grade without the 0.5 s that
importing sympy (and reading the answers) takes.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from autograder import __version__
from autograder.authoring.assignment import Assignment
from autograder.authoring.masters import default_masters
from autograder.authoring.references import locate
from autograder.storage import cache_dir

PACKAGE = Path(__file__).resolve().parents[1]
COMPUTED_BY = (PACKAGE / "authoring" / "catalogue.py", PACKAGE / "sandbox" / "inside" / "codec.py",
               PACKAGE / "authoring" / "masters.py")
"""The grader's modules the cached answers follow from: the catalogue that computes them, the
codec that stores them, the reader of the masters whose prose the cache keeps."""


def cache_key(assignment: Assignment) -> str:
    """A hash of everything the answers follow from: the modules in ``COMPUTED_BY``, the toml,
    every source file of the modules its references are in, and the handout's masters."""
    digest = hashlib.sha256(__version__.encode())
    folder = assignment.source.parent
    references = {part.reference for q in assignment.questions for part in q.parts
                  if part.reference}
    homes = {path for spec in references for path in locate(spec, folder).home}
    masters = default_masters(assignment)
    handout = sorted(masters.iterdir()) if (masters / "handout.toml").is_file() else []
    for path in [*COMPUTED_BY, assignment.source, *sorted(homes),
                 *(p for p in handout if p.is_file())]:
        digest.update(path.name.encode() + b"\0")  # (not where: a rerun from elsewhere)
        digest.update(path.read_bytes())
    return digest.hexdigest()[:20]


def cache_path(assignment: Assignment, directory: Path | None = None) -> tuple[Path, str]:
    """Where ``assignment``'s answers are cached (in ``directory``, else the cache folder),
    and the key the cache there must hold."""
    key = cache_key(assignment)
    return (directory or cache_dir()) / f"{assignment.id}-{key}.json", key


def is_cached(assignment: Assignment, directory: Path | None = None) -> bool:
    """Whether the answers of ``assignment`` are cached (in ``directory``, else the cache
    folder) and up to date; found without sympy, which reading them needs."""
    import json

    path, key = cache_path(assignment, directory)
    try:
        return json.loads(path.read_text(encoding="utf-8")).get("key") == key
    except (OSError, ValueError, AttributeError):
        return False
