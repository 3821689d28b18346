"""Assignments as data, one folder each: an assignment.toml (questions, points, answer names,
aliases, mistakes), handout/ masters and samples/.  ``graspgrade`` grades against DEFAULT
unless told otherwise.

In the student kit this package holds one assignment, DEFAULT, whose folder has the sealed
key (``key.json``) in place of its reference, handout and samples.
"""

from pathlib import Path

DEFAULT = "week3"
KIT = False  # True in the student kit
KEY = "key.json"


def bundled() -> dict[str, Path]:
    """The assignments shipped here, by folder name."""
    root = Path(__file__).parent
    return {folder.name: folder / "assignment.toml" for folder in sorted(root.iterdir())
            if (folder / "assignment.toml").is_file()}


def sealed_key() -> Path | None:
    """Where the student kit's sealed key is (whether or not it is still there); None in
    the full graspgrade."""
    return Path(__file__).parent / DEFAULT / KEY if KIT else None
