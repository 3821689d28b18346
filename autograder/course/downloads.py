"""What a folder of downloaded submissions holds: one entry per submission, with its student.

Each entry of the folder is one submission (a .py, an .ipynb, a folder or a .zip), except
for two export layouts that are regrouped per student:

- Canvas names every file ``login_[late_]userid_fileid_original.py``; the files of one user
  become one submission, named after the student, late when Canvas says so.  A file the
  student handed in again comes back as ``original-1.py``, ``original-2.py``...: of the
  versions of one file only the newest (highest suffix, then highest Canvas file id) is
  graded, and the entry says which one it took;
- Gradescope exports one ``submission_NNN/`` folder per submission, with the students'
  names, ids, emails and the upload time in a ``submission_metadata.yml`` (top-level, or
  inside each folder).

Light on purpose (standard library only): the batch's parent process lists the folder
before any worker starts.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from datetime import datetime
from pathlib import Path

CANVAS = re.compile(r"^(?P<login>[a-z0-9]+)_(?P<late>late_)?(?P<uid>\d+)_(?P<fid>\d+)_"
                    r"(?P<file>.+)$", re.I)
GRADESCOPE_FOLDER = re.compile(r"^submission_\d+$")
RESERVED = re.compile(r"\.notebook\d*$")
"""Ids that would take the name of another submission's page (``<id>.notebook.html``)."""
VERSION = re.compile(r"^(?P<base>.+?)-(?P<n>\d+)(?P<suffix>\.[^.]*)?$")


@dataclass(frozen=True)
class Student:
    """One student of a submission, with whatever ids the download gives."""

    name: str
    canvas: str = ""  # Canvas user id
    sid: str = ""  # student id (Gradescope's SID)
    email: str = ""

    @property
    def ids(self) -> dict[str, str]:
        return {k: v for k, v in (("canvas", self.canvas), ("sid", self.sid),
                                  ("email", self.email)) if v}


@dataclass(frozen=True)
class Entry:
    """One submission of a batch: its name (the submission's id: its state row, reports and
    gradebook row), its students, the paths it is made of, and the name it would have had
    if another entry had not had it too.  ``set_aside`` are older versions of its files that
    are not graded; ``submitted`` is the upload time, when the download says it and it can
    be read (``uploaded`` is its text, for a download that should say it)."""

    name: str
    students: tuple[Student, ...]
    paths: tuple[Path, ...]
    renamed_from: str = ""
    late: bool = False
    submitted: datetime | None = None
    uploaded: str | None = None  # the upload time as the download writes it (Gradescope)
    set_aside: tuple[str, ...] = ()
    notices: tuple[str, ...] = ()  # sentences for the report and gradebook

    @property
    def student(self) -> str:
        """The students as the gradebook shows them: "Jane Doe (4242)", "doejohn (23456)"."""
        return ", ".join(s.name + (f" ({s.canvas or s.sid})" if s.canvas or s.sid else "")
                         for s in self.students)

    @property
    def canvas(self) -> bool:
        return any(s.canvas for s in self.students)

    @property
    def origin(self) -> str:
        """What the entry is in the batch folder: ``carl.py``, ``carl/``, Canvas files."""
        if self.canvas:
            return f"the Canvas files of {self.student}"
        return self.paths[0].name + ("/" if self.paths[0].is_dir() else "")


# ----------------------------------------------------------------------------- Gradescope

@dataclass
class _Upload:
    students: list[dict[str, str]] = field(default_factory=list)
    created: str = ""


def _unquote(text: str) -> str:
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        text = text[1:-1]
    return text


def _scalars(text: str) -> Iterator[tuple[int, bool, str, str]]:
    """The ``:key: value`` lines of a Gradescope YAML file as (indent, list item, key,
    value), with a value written over several lines read whole: a block (``|-``, ``>``),
    whose lines are the value whatever they look like, or a quoted string left open.  A
    name holding newlines is written as a block, so its lines never read as keys."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        pair = re.match(r"^(\s*)(-\s*)?:([a-z_]+):[ \t]*(.*?)\s*$", lines[i])
        i += 1
        if not pair:
            continue
        column = len(pair.group(1)) + len(pair.group(2) or "")
        value = pair.group(4)
        if re.fullmatch(r"[|>][+-]?\d?", value):
            block = []
            while i < len(lines) and (not lines[i].strip() or
                                      len(lines[i]) - len(lines[i].lstrip()) > column):
                block.append(lines[i].strip())
                i += 1
            value = ("\n" if value[0] == "|" else " ").join(block).strip()
        elif value[:1] in ("'", '"'):
            while not _closed(value) and i < len(lines):
                value += " " + lines[i].strip()
                i += 1
        yield len(pair.group(1)), bool(pair.group(2)), pair.group(3), _unquote(value)


def _closed(quoted: str) -> bool:
    return len(quoted) >= 2 and quoted[-1] == quoted[0]


def gradescope_metadata(text: str) -> dict[str, _Upload]:
    """Submission folder ("" for a folder's own file) -> its submitters and upload time,
    read from a Gradescope ``submission_metadata.yml`` (only the keys used here: each
    submitter's name, sid and email, and the submission's own created_at)."""
    uploads: dict[str, _Upload] = {}
    chunks = re.split(r"^(submission_\d+):[ \t]*$", text, flags=re.M)
    for folder, body in zip([""] + chunks[1::2], chunks[0::2]):
        upload = _Upload()
        submitters = None  # the indent of the open `:submitters:` list
        for indent, item, key, value in _scalars(body):
            if submitters is not None and indent <= submitters and not item:
                submitters = None
            if key == "submitters":
                submitters = indent
            elif submitters is not None and key in ("name", "sid", "email"):
                if item or not upload.students:
                    upload.students.append({})
                upload.students[-1][key] = value
            elif key == "created_at" and submitters is None and not item and indent <= 2:
                upload.created = value
        if folder or upload.students or upload.created:
            uploads[folder] = upload
    return uploads


def _when(text: str) -> datetime | None:
    """Gradescope's ``2026-10-01 12:00:00.123456789 -07:00`` as an aware datetime."""
    match = re.match(r"^(\d{4}-\d\d-\d\d)[ T](\d\d:\d\d:\d\d)(?:\.\d+)?\s*([+-]\d\d:?\d\d|Z)?$",
                     text.strip())
    if not match:
        return None
    zone = (match.group(3) or "+00:00").replace("Z", "+00:00")
    try:
        return datetime.fromisoformat(f"{match.group(1)}T{match.group(2)}{zone}")
    except ValueError:
        return None


def _gradescope_entry(path: Path, top: dict[str, _Upload]) -> Entry:
    upload = top.get(path.name) or gradescope_metadata(_read(path / "submission_metadata.yml")
                                                       ).get("", _Upload())
    students = tuple(Student(s.get("name", "") or path.name, sid=s.get("sid", ""),
                             email=s.get("email", "")) for s in upload.students)
    return Entry(path.name, students or (Student(path.name),), (path,),
                 submitted=_when(upload.created), uploaded=upload.created)


# ----------------------------------------------------------------------------- Canvas

def _version(path: Path, originals: set[str]) -> tuple[str, int, int]:
    """A Canvas file's original name without its resubmission suffix, that suffix (0 for
    none) and Canvas's file id: the newest version has the largest (suffix, id).  A name
    ending in ``-N`` is a version only when the name without it was handed in too, so
    ``hw-2.py`` is a file of its own, and ``hw-2-1.py`` its second version."""
    original, fid = canvas_original(path), int(CANVAS.match(path.name)["fid"])
    version = VERSION.match(original)
    base = version and version["base"] + (version["suffix"] or "")
    if base in originals:
        return base, int(version["n"]), fid
    return original, 0, fid


def _canvas_entry(key: str, paths: list[Path]) -> Entry:
    first = CANVAS.match(paths[0].name)
    originals = {canvas_original(p) for p in paths}
    versions: dict[str, list[Path]] = {}
    for path in paths:
        versions.setdefault(_version(path, originals)[0], []).append(path)
    kept, aside, notices = [], [], []
    for base, group in sorted(versions.items()):
        group.sort(key=lambda p: _version(p, originals)[1:])
        kept.append(group[-1])
        if len(group) > 1:
            older = [canvas_original(p) for p in group[:-1]]
            aside += older
            notices.append(f"{len(group)} versions of {base}: graded the newest, "
                           f"{canvas_original(group[-1])}, and set aside {', '.join(older)}")
    late = any(CANVAS.match(p.name)["late"] for p in kept)
    return Entry(key, (Student(first["login"], canvas=first["uid"]),), tuple(sorted(kept)),
                 late=late, set_aside=tuple(aside), notices=tuple(notices))


def canvas_original(path: Path) -> str:
    """The name the student gave a Canvas file."""
    match = CANVAS.match(path.name)
    return match["file"] if match else path.name


# ----------------------------------------------------------------------------- the folder

def discover(folder: Path) -> list[Entry]:
    """The submissions in ``folder``, one entry each."""
    top = gradescope_metadata(_read(folder / "submission_metadata.yml"))
    canvas: dict[str, list[Path]] = {}
    entries = []
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "submission_metadata.yml":
            continue
        match = CANVAS.match(path.name) if path.is_file() else None
        if match:
            canvas.setdefault(f"{match['login']}_{match['uid']}", []).append(path)
        elif path.is_dir() and GRADESCOPE_FOLDER.match(path.name):
            entries.append(_gradescope_entry(path, top))
        elif path.is_dir() or path.suffix.lower() in (".py", ".ipynb", ".zip"):
            entries.append(Entry(path.stem if path.is_file() else path.name,
                                 (Student(path.stem),), (path,)))
    entries += [_canvas_entry(key, paths) for key, paths in canvas.items()]
    return _unique(entries)


def _unique(entries: list[Entry]) -> list[Entry]:
    """The entries with names that are unique, and the same on every run over the folder.

    A file whose name (without its extension) another entry has too is named by its whole
    file name instead: ``carl/`` stays ``carl``, ``carl.py`` becomes ``carl.py``.  Should a
    name still be shared (a folder named like a Canvas student, ``carl.py`` beside
    ``carl.py.zip``), the later ones in file-name order get ``~2``, ``~3``...; so does a
    name ending like a notebook's page (``x.notebook``).
    """
    shared = Counter(e.name for e in entries)
    whole = [replace(e, name=e.paths[0].name, renamed_from=e.name)
             if shared[e.name] > 1 and not e.canvas and e.paths[0].is_file() else e
             for e in entries]
    names = {e.name for e in whole}
    taken: set[str] = set()
    unique = []
    for entry in sorted(whole, key=lambda e: (e.name, [p.name for p in e.paths])):
        name, n = entry.name, 1
        while name in taken or (name != entry.name and name in names) or RESERVED.search(name):
            n += 1
            name = f"{entry.name}~{n}"
        taken.add(name)
        unique.append(entry if name == entry.name else
                      replace(entry, name=name, renamed_from=entry.renamed_from or entry.name))
    return sorted(unique, key=lambda e: e.name)


def renames(entries: list[Entry]) -> list[str]:
    """One sentence per name that several entries have, saying which id each one got."""
    notes = []
    for name in sorted({e.renamed_from for e in entries if e.renamed_from}):
        group = [e for e in entries if name in (e.name, e.renamed_from)]
        notes.append(f"{len(group)} entries are named {name!r}: "
                     + ", ".join(f"{e.origin} → {e.name!r}" for e in group))
    return notes


def _read(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
