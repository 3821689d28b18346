"""Where the grader keeps its files, and how it writes them so no reader sees half a file.

Light on purpose (standard library only): the run stage uses it before sympy is imported.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename in the same folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cache_dir() -> Path:
    """``$GRASPGRADE_CACHE``, else ``$XDG_CACHE_HOME/graspgrade``, else ``~/.cache/graspgrade``."""
    if os.environ.get("GRASPGRADE_CACHE"):
        return Path(os.environ["GRASPGRADE_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "graspgrade"
