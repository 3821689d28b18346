"""Where the grader keeps its files, and how it writes them so no reader sees half a file.

Light on purpose (standard library only): the run stage uses it before sympy is imported.
"""

from __future__ import annotations

import os
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _umask() -> int:
    """The process's umask (read by setting it, so put straight back)."""
    mask = os.umask(0o077)
    os.umask(mask)
    return mask


def write_atomically(path: Path, text: str | bytes) -> None:
    """Write ``text`` (UTF-8) or bytes to ``path`` through a temporary file and a rename in
    the same folder.

    The file gets the permissions an ``open()`` would have given it under the umask (the
    temporary file starts private, as ``mkstemp`` makes it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(text.encode("utf-8") if isinstance(text, str) else text)
            if hasattr(os, "fchmod"):
                os.fchmod(out.fileno(), 0o666 & ~_umask())
        if not hasattr(os, "fchmod"):  # (Windows, before Python 3.13)
            os.chmod(tmp, 0o666 & ~_umask())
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


def remove_tree(path: str | os.PathLike) -> None:
    """Remove ``path`` and everything under it, however deep, and never raise.

    Student code may leave a tree deeper than Python's recursion limit, or whose paths are
    longer than the system's, in a run's folders; ``shutil.rmtree`` would fail on both.
    This walks down through folder descriptors, one level at a time, without recursion and
    without following symbolic links; what cannot be removed is left, silently.  Where the
    system has no folder descriptors (Windows), ``shutil.rmtree`` does it instead: it does not
    follow links or junctions either, and paths there are too short for a tree deeper than
    its recursion (which is caught, should it come).
    """
    if not _FOLDER_DESCRIPTORS:
        _remove_by_path(path)
        return
    flags = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW
    try:
        top = os.open(path, flags)
    except OSError:
        try:
            os.unlink(path)
        except OSError:
            pass
        return
    stack = [(top, _subfolders(top), None)]  # (folder, its subfolders left, its name)
    while stack:
        folder, pending, _ = stack[-1]
        if pending:
            name = pending.pop()
            try:
                os.chmod(name, 0o700, dir_fd=folder)  # one the student closed to its owner
                inner = os.open(name, flags, dir_fd=folder)
            except OSError:
                continue
            stack.append((inner, _subfolders(inner), name))
            continue
        os.close(folder)
        _, _, name = stack.pop()
        if stack:
            try:
                os.rmdir(name, dir_fd=stack[-1][0])
            except OSError:
                pass
    try:
        os.rmdir(path)
    except OSError:
        pass


_FOLDER_DESCRIPTORS = (hasattr(os, "O_DIRECTORY") and os.scandir in os.supports_fd
                       and {os.open, os.chmod, os.rmdir, os.unlink} <= os.supports_dir_fd)


def _remove_by_path(path: str | os.PathLike) -> None:
    """:func:`remove_tree` by path names, for systems without folder descriptors."""
    def retry(function, name, _):  # a read-only entry (the student's), made writable once
        try:
            os.chmod(name, stat.S_IREAD | stat.S_IWRITE | stat.S_IEXEC)
            function(name)
        except OSError:
            pass

    handler = {"onexc" if sys.version_info >= (3, 12) else "onerror": retry}
    try:
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, **handler)
        else:
            os.unlink(path)
    except (OSError, RecursionError):
        pass


def _subfolders(folder: int) -> list[str]:
    """Remove every entry of ``folder`` that is not a folder; return the names of the rest."""
    found = []
    try:
        with os.scandir(folder) as entries:
            for entry in entries:
                try:
                    if entry.is_dir(follow_symlinks=False):
                        found.append(entry.name)
                    else:
                        os.unlink(entry.name, dir_fd=folder)
                except OSError:
                    continue
    except OSError:
        pass
    return found


@contextmanager
def scratch_folder(prefix: str) -> Iterator[str]:
    """A new temporary folder, private to its creator, removed by :func:`remove_tree`."""
    folder = tempfile.mkdtemp(prefix=prefix)
    try:
        yield folder
    finally:
        remove_tree(folder)
