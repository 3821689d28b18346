"""Collecting: a submission (a .py file, a folder or a .zip) laid out in a private folder.

Symbolic links, paths outside the submission and oversized trees are refused, zips in a
folder are unpacked in place, and files that cannot be Python source are screened out
before any process is started for them.  The course's own files (an assignment's helper
modules and data) are put beside the hand-in's unless it has a file of that name.

Every file of a hand-in is run (scripts and notebooks), read (Markdown and PDF write-ups)
or named in a notice saying why it is not graded: nothing is left out in silence.
"""

from __future__ import annotations

import codecs
import io
import os
import shutil
import tempfile
import tokenize
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from autograder.sandbox.results import RunError
from autograder.storage import remove_tree

SKIP_DIRS = {"__pycache__", ".ipynb_checkpoints", ".git", "__MACOSX", ".venv", "venv"}
MAX_SUBMISSION_BYTES = 64 * 1024 * 1024
MAX_SUBMISSION_ENTRIES = 2000
"""Files and folders of a submission together (a folder per file can be a deep path of
them): well within what the folder a confined run is given holds (``confine.OWN``)."""
TOO_MANY_ENTRIES = (f"the submission has more than {MAX_SUBMISSION_ENTRIES:,} files and "
                    "folders; those from here on were left out")
MAX_FOLDER_DEPTH = 32  # folders inside a submission, and characters in one of its paths
MAX_PATH_CHARS = 1024


@dataclass
class Submission:
    """The files of one submission, laid out in a private folder ``root``."""

    name: str
    root: Path
    files: list[str]  # scripts and notebooks, relative to root
    problems: list[RunError] = field(default_factory=list)
    _private: bool = False  # root is the grader's own copy, removed by close()
    writeups: list[str] = field(default_factory=list)  # .md and .pdf files, relative to root
    notices: list[str] = field(default_factory=list)  # the files neither run nor read, and why

    def close(self) -> None:
        if self._private:
            remove_tree(self.root)
            self._private = False


def _safe_parts(name: str) -> tuple[str, ...] | None:
    path = PurePosixPath(name.replace("\\", "/"))
    if path.is_absolute() or any(p in ("..", "") for p in path.parts):
        return None
    return path.parts


def _visible(parts: tuple[str, ...]) -> bool:
    return not any(p in SKIP_DIRS or p.startswith(".") for p in parts)


def _too_deep(name: str, folders: int) -> RunError | None:
    """The error for a path nested deeper, or named longer, than a submission may be."""
    shown = name if len(name) <= 120 else name[:60] + "…" + name[-40:]
    if folders > MAX_FOLDER_DEPTH:
        return RunError(shown, "unreadable", f"it is {folders} folders deep, and at most "
                                             f"{MAX_FOLDER_DEPTH} are read; it was left out")
    if len(name) > MAX_PATH_CHARS:
        return RunError(shown, "unreadable", f"its path is {len(name):,} characters long, and "
                                             f"at most {MAX_PATH_CHARS:,} are read; it was "
                                             "left out")
    return None


def _copy_files(source: Path, dest: Path, problems: list[RunError]) -> None:
    """Copy the regular files under ``source``; symlinks and oversized trees are refused.

    A .zip in the folder (an LMS's download of a zipped hand-in, put in a folder with the
    student's other files) is unpacked into a folder of its whole name (``hw.zip/``, which
    no folder beside it can have), with a zip's own checks and what is left of the
    submission's size and file count; zips inside it are not."""
    total = count = 0
    for dirpath, dirnames, filenames in os.walk(source, followlinks=False):
        rel_dir = Path(dirpath).relative_to(source)
        for name in [*dirnames, *filenames]:
            if not _utf8(name):
                problems.append(RunError(str(rel_dir / shown(name)), "unreadable",
                                         "its name is not UTF-8 (as some unzip tools leave "
                                         "names): rename it"))
        dirnames[:] = sorted(d for d in dirnames if _visible((d,)) and _utf8(d))
        filenames = [name for name in filenames if _utf8(name)]
        deep = _too_deep(str(rel_dir), len(rel_dir.parts)) if dirnames else None
        if deep:  # (os.walk recurses: a deeper tree is not even walked)
            problems.append(deep)
            dirnames[:] = []
        count += len(dirnames)  # each folder counts as an entry, made or not
        if count > MAX_SUBMISSION_ENTRIES:
            problems.append(RunError(str(rel_dir / dirnames[0]), "unreadable",
                                     TOO_MANY_ENTRIES))
            return
        for name in sorted(filenames):
            src = Path(dirpath) / name
            rel = rel_dir / name
            if src.is_symlink() or not src.is_file() or not _visible((name,)):
                if src.is_symlink():
                    problems.append(RunError(str(rel), "unreadable",
                                             "symbolic links are not followed; submit the file"))
                continue
            total += src.stat().st_size
            count += 1
            if total > MAX_SUBMISSION_BYTES or count > MAX_SUBMISSION_ENTRIES:
                problems.append(RunError(str(rel), "unreadable",
                                         "the submission is too large; files from here on "
                                         "were left out" if total > MAX_SUBMISSION_BYTES
                                         else TOO_MANY_ENTRIES))
                return
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            if src.suffix.lower() == ".zip":  # what it unpacks to counts, not the zip
                size, entries = _extract_zip(src, dest / rel, problems,
                                             MAX_SUBMISSION_BYTES - total,
                                             MAX_SUBMISSION_ENTRIES - count)
                total += size - src.stat().st_size
                count += entries - 1
            else:
                shutil.copyfile(src, dest / rel)


def shown(name: str) -> str:
    """A name read from the disk as it can be shown: the bytes of it that are not UTF-8
    (which Python keeps as surrogates) as U+FFFD."""
    return os.fsencode(name).decode("utf-8", "replace")


def _utf8(name: str) -> bool:
    """Whether a file name read from the disk is text (Python keeps bytes that are not UTF-8
    in a name as surrogates, which no report or JSON can hold)."""
    try:
        name.encode("utf-8")
        return True
    except UnicodeEncodeError:
        return False


def _extract_zip(archive: Path, dest: Path, problems: list[RunError],
                 budget: int = MAX_SUBMISSION_BYTES, room: int = MAX_SUBMISSION_ENTRIES
                 ) -> tuple[int, int]:
    """Unpack ``archive`` into ``dest``, at most ``budget`` bytes and ``room`` entries (its
    files and the folders they are in); returns the bytes and the entries unpacked."""
    total = written = 0
    folders: set[tuple[str, ...]] = set()
    try:
        with zipfile.ZipFile(archive) as zf:
            members = zf.infolist()
            if len(members) > room:
                raise zipfile.BadZipFile(f"it holds {len(members)} entries, more than the "
                                         f"{room} left for the submission")
            for info in members:
                parts = _safe_parts(info.filename)
                if info.is_dir():
                    continue
                if parts is None:
                    problems.append(RunError(info.filename, "unreadable",
                                             "paths outside the archive are not extracted"))
                    continue
                if not _visible(parts) or (info.external_attr >> 16) & 0o170000 == 0o120000:
                    continue
                deep = _too_deep(info.filename, len(parts) - 1)
                if deep:
                    problems.append(deep)
                    continue
                total += info.file_size
                if total > budget:
                    raise zipfile.BadZipFile(f"it unpacks to more than {budget >> 20} MB, "
                                             "the space left for the submission")
                folders.update(parts[:depth] for depth in range(1, len(parts)))
                if written + 1 + len(folders) > room:
                    raise zipfile.BadZipFile(f"its files and folders are more than the {room} "
                                             "entries left for the submission")
                target = dest.joinpath(*parts)
                target.parent.mkdir(parents=True, exist_ok=True)
                with zf.open(info) as src, open(target, "wb") as out:
                    shutil.copyfileobj(src, out, 1 << 20)
                written += 1
    except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError,
            ValueError) as exc:  # (ValueError: a name flagged UTF-8 that is not, say)
        problems.append(RunError(archive.name, "unreadable", f"not a readable zip file: {exc}"))
    return total, written + len(folders)


UNREAD_ENCODINGS = frozenset({"punycode", "idna"})
"""Source encodings a file may declare but is not read in: their decoders, pure Python, take
time growing with the square of the text, here in the grader's process, and no editor
saves code in them."""


def _encoding(data: bytes) -> str:
    """The encoding Python reads a script's bytes in (its byte-order mark's or coding line's,
    else UTF-8); a SyntaxError or LookupError for one it cannot, or that is not read."""
    encoding, _ = tokenize.detect_encoding(io.BytesIO(data).readline)
    if codecs.lookup(encoding).name in UNREAD_ENCODINGS:
        raise LookupError(f"it declares the encoding {encoding!r}, which is not read")
    return encoding


def python_text(data: bytes) -> str:
    """A script's bytes as Python reads them: in :func:`_encoding` (a cp1252 en dash in
    ``# Q1.1 – two fingers`` stays a dash), else UTF-8; bytes that do not decode are U+FFFD."""
    try:
        return data.decode(_encoding(data), "replace")
    except (SyntaxError, LookupError, ValueError, TypeError):
        return data.decode("utf-8", "replace")


def _screen(root: Path, rel: str) -> RunError | None:
    """Refuse files that cannot be Python source before starting a process for them."""
    data = (root / rel).read_bytes()
    if not data.strip():
        return RunError(rel, "unreadable", "the file is empty")
    if b"\x00" in data:
        return RunError(rel, "unreadable", "this is not a text file (it contains binary data)")
    try:
        data.decode(_encoding(data))
    except (SyntaxError, LookupError, ValueError, TypeError) as exc:  # (UnicodeError too)
        return RunError(rel, "unreadable",
                        f"Python cannot read this file's text ({exc}); save it as UTF-8, or "
                        "declare its encoding in a '# -*- coding: ... -*-' first line")
    return None


RUN = (".py", ".ipynb")
WRITEUPS = (".md", ".markdown", ".pdf")
IMAGES = (".png", ".jpg", ".jpeg", ".gif", ".svg", ".bmp", ".tif", ".tiff", ".webp")
DATA = (".csv", ".tsv", ".txt", ".json", ".dat", ".npy", ".npz", ".mat", ".xlsx", ".toml",
        ".yaml", ".yml")
COMPILED = (".pyc", ".pyo", ".so", ".pyd", ".dylib", ".egg", ".whl", ".pyz")
"""Compiled code a script can import (bytecode, native modules, zip archives it can put on
its path), which nobody can read: a run uses what the hand-in's source says.  (Its source
can still write such files as it runs: this keeps the hand-in readable, it is no barrier.)"""
MAX_NOTICES = 50


def _not_graded(rel: str) -> str:
    """Why a file of a hand-in that is neither run nor read is not graded."""
    suffix = PurePosixPath(rel).suffix.lower()
    if suffix in IMAGES:
        return f"{rel}: an image, not graded (a figure a script or notebook draws is kept " \
               "and shown with the report)"
    if suffix in DATA:
        return f"{rel}: data the scripts may read, not graded itself"
    return f"{rel}: not graded (the grader runs .py scripts and .ipynb notebooks and reads " \
           ".md and .pdf write-ups)"


def _lay_out_course_files(root: Path, course: dict[str, Path]) -> set[str]:
    """Put each of the course's files beside the hand-in's, unless it has one of that name;
    returns the names of those that are the course's own (put there, or the same bytes)."""
    own = set()
    for rel, source in course.items():
        target = root / rel
        if not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, target)
            own.add(rel)
        elif target.is_file() and target.read_bytes() == source.read_bytes():
            own.add(rel)
    return own


def collect(path: Path, course: dict[str, Path] | None = None) -> Submission:
    """Lay out the submission at ``path`` (file, folder or .zip) in a private folder, with
    the ``course``'s files (their paths in the hand-in, and where they are) beside it."""
    path = Path(path)
    root = Path(tempfile.mkdtemp(prefix="graspgrade-sub-"))
    problems: list[RunError] = []
    try:
        if path.is_dir():
            _copy_files(path, root, problems)
        elif path.suffix.lower() == ".zip":
            _extract_zip(path, root, problems)
        elif path.is_file():  # (named as it can be shown: its name is the hand-in's)
            shutil.copyfile(path, root / shown(path.name))
        else:
            problems.append(RunError(path.name, "unreadable", "no such file or folder"))
    except BaseException:
        remove_tree(root)
        raise
    handed_in = sorted(p for p in root.rglob("*") if p.is_file())
    courses = _lay_out_course_files(root, course or {})
    files, writeups, notices = [], [], []
    for file in handed_in:
        rel = file.relative_to(root).as_posix()
        suffix = file.suffix.lower()
        if rel in courses:
            notices.append(f"{rel}: the course's own file, not graded")
        elif suffix in COMPILED:  # (out of the runs' copy too: never imported in its stead)
            file.unlink()
            notices.append(f"{rel}: compiled code, left out: a hand-in is run from its "
                           "source (.py)")
        elif suffix in RUN and file.suffix == suffix:
            if file.name.startswith("__"):
                continue  # a package's __init__.py: imported, not run
            problem = _screen(root, rel) if suffix == ".py" else None
            if problem:
                problems.append(problem)
            else:
                files.append(rel)
        elif suffix in WRITEUPS:
            writeups.append(rel)
        else:
            notices.append(_not_graded(rel))
    if len(notices) > MAX_NOTICES:  # the last line counts at least two files
        notices = notices[:MAX_NOTICES - 1] + [f"and {len(notices) - MAX_NOTICES + 1} other "
                                               "files, not graded"]
    if not files and not writeups and not problems:
        problems.append(RunError(path.name, "unreadable",
                                 "no Python files (.py), notebooks (.ipynb) or write-ups (.md, "
                                 ".pdf) were found"))
    return Submission(path.stem if path.suffix else path.name, root, files, problems, True,
                      writeups, notices)
