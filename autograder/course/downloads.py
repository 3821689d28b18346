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
  inside each folder), read by PyYAML's safe loader with its size bounded, before and
  after aliases are written out.  A file or a submission's part of it that cannot be read
  is a notice of each submission it leaves without its students.

Light on purpose (the standard library and PyYAML): the batch's parent process lists the
folder before any worker starts.
"""

from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field, replace
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml

from autograder.sandbox import shown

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
        return shown(self.paths[0].name) + ("/" if self.paths[0].is_dir() else "")


# ----------------------------------------------------------------------------- Gradescope

METADATA = "submission_metadata.yml"
MAX_METADATA_BYTES = 1_000_000
"""The most of a ``submission_metadata.yml`` that is read (a class's is a few KB)."""
MAX_METADATA_NODES = 100_000
"""The most values (mappings, lists and scalars) a metadata file may hold, each alias counted
as the values it names (a class's file holds a few dozen per submission).  Counted on the
parser's events, which stop there, before anything is built: PyYAML builds an alias as the
one object it names, but whatever walks the result follows every alias, and PyYAML's own
cost grows with the values, tens of microseconds each."""
MAX_METADATA_DEPTH = 100
"""The deepest a metadata file may nest its values (Gradescope's nest a few deep): PyYAML's
pure-Python scanner takes time growing with the square of the depth."""
MAX_PROBLEMS = 5
"""The most values of the wrong shape a submission's notices name one by one."""

_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's, where PyYAML has it


class _MetadataLoader(_SAFE_LOADER):
    """PyYAML's safe loader, reading every plain scalar as the text it is: a name, an id or
    an upload time is kept as Gradescope wrote it (an SID ``0042`` is no octal 34, a
    ``created_at`` no datetime cut to microseconds, a nil the empty text), and ``<<`` is no
    merge key.  A tag PyYAML does not know (Ruby's ``!ruby/object:...``) is read as the plain
    mapping, list or text it tags, so that one odd value costs nothing else."""

    yaml_implicit_resolvers: dict = {}


def _untagged(loader: _MetadataLoader, node: yaml.Node):
    """A value under a tag PyYAML does not know, as the plain value it tags."""
    if isinstance(node, yaml.MappingNode):
        return loader.construct_yaml_map(node)
    if isinstance(node, yaml.SequenceNode):
        return loader.construct_yaml_seq(node)
    return loader.construct_scalar(node)


_MetadataLoader.add_constructor(None, _untagged)


class MetadataError(ValueError):
    """A ``submission_metadata.yml`` says nothing usable; the message says why, completing
    a sentence about the file."""


@dataclass
class _Upload:
    students: list[dict[str, str]] = field(default_factory=list)
    created: str = ""
    problems: list[str] = field(default_factory=list)  # what of it could not be read, and why


def _check_size(data: str | bytes) -> None:
    """Refuse a document holding more than :data:`MAX_METADATA_NODES` values once its
    aliases are written out, nesting them deeper than :data:`MAX_METADATA_DEPTH`, or with an
    alias inside the value it names (a loop), reading no further than that many events of
    the parser."""
    loader = _MetadataLoader(data)
    total, sizes, started, open_anchors = 0, {}, [], set()
    try:
        while loader.check_event():
            event = loader.get_event()
            if isinstance(event, yaml.AliasEvent):
                if event.anchor in open_anchors:
                    raise MetadataError("has an alias inside the value it names (a loop): "
                                        "not read")
                total += sizes.get(event.anchor, 1)  # (an unknown one: the composer says)
            elif isinstance(event, yaml.ScalarEvent):
                total += 1
                if event.anchor:
                    sizes[event.anchor] = 1
            elif isinstance(event, yaml.CollectionStartEvent):
                started.append((event.anchor, total))
                if len(started) > MAX_METADATA_DEPTH:
                    raise MetadataError(f"nests values more than {MAX_METADATA_DEPTH} deep: "
                                        "not read")
                if event.anchor:
                    open_anchors.add(event.anchor)
                total += 1
            elif isinstance(event, yaml.CollectionEndEvent):
                anchor, before = started.pop()
                if anchor:
                    open_anchors.discard(anchor)
                    sizes[anchor] = total - before
            if total > MAX_METADATA_NODES:
                raise MetadataError(f"holds more than {MAX_METADATA_NODES:,} values, each alias "
                                    "counted as the values it names: not read")
    finally:
        loader.dispose()


def _document(data: str | bytes) -> Any:
    """The one YAML document in ``data``, built by :class:`_MetadataLoader` once
    :func:`_check_size` has found it of bounded size."""
    try:
        _check_size(data)
        loader = _MetadataLoader(data)
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).strip().splitlines()[0]
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise MetadataError(f"is not valid YAML ({problem}{where}): not read") from None


def _kind(value: Any) -> str:
    return {dict: "a mapping", list: "a list", str: "text"}.get(
        type(value), "empty" if value is None else f"of type {type(value).__name__}")


def _submission(value: Any, where: str) -> _Upload:
    """The submitters and upload time in ``value``, the mapping Gradescope writes for one
    submission (``:submitters:``, a list of mappings with ``:name:``, ``:sid:`` and
    ``:email:``, and ``:created_at:``); what is not of that shape is a problem, in words."""
    upload = _Upload()
    if not isinstance(value, dict):
        upload.problems.append(f"{where} is {_kind(value)}, not a mapping")
        return upload
    submitters = value.get(":submitters")
    if submitters is not None and not isinstance(submitters, list):
        upload.problems.append(f"{where}'s :submitters: is {_kind(submitters)}, not a list")
    for n, submitter in enumerate(submitters if isinstance(submitters, list) else (), 1):
        if not isinstance(submitter, dict):
            upload.problems.append(f"{where}'s submitter {n} is {_kind(submitter)}, "
                                   "not a mapping")
            continue
        student = {}
        for key in ("name", "sid", "email"):
            text = _text(submitter.get(f":{key}"), f"{where}'s submitter {n}'s :{key}:",
                         upload.problems)
            if text:
                student[key] = text
        upload.students.append(student)
    upload.created = _text(value.get(":created_at"), f"{where}'s :created_at:",
                           upload.problems)
    return upload


def _text(value: Any, what: str, problems: list[str]) -> str:
    if value is None or isinstance(value, str):
        return (value or "").strip()
    problems.append(f"{what} is {_kind(value)}, not text")
    return ""


def gradescope_metadata(data: str | bytes) -> dict[str, _Upload]:
    """Submission folder ("" for a folder's own file) -> its submitters and upload time,
    read from a Gradescope ``submission_metadata.yml`` (only the keys used here: each
    submitter's name, sid and email, and the submission's own created_at).  A file that
    says nothing usable raises :class:`MetadataError`."""
    document = _document(data)
    if not isinstance(document, dict):
        raise MetadataError(f"is {_kind(document)}, not a mapping of submissions: not read")
    uploads = {str(key): _submission(value, str(key)) for key, value in document.items()
               if GRADESCOPE_FOLDER.match(str(key))}
    if ":submitters" in document or ":created_at" in document:
        uploads[""] = _submission(document, "the file")
    return uploads


def read_metadata(path: Path) -> dict[str, _Upload]:
    """:func:`gradescope_metadata` of the file at ``path`` (none: no submissions), read no
    further than :data:`MAX_METADATA_BYTES`."""
    try:
        with path.open("rb") as file:
            data = file.read(MAX_METADATA_BYTES + 1)
    except FileNotFoundError:
        return {}
    except OSError as exc:
        raise MetadataError(f"cannot be read ({exc.strerror or exc})") from None
    if len(data) > MAX_METADATA_BYTES:
        raise MetadataError(f"is larger than {MAX_METADATA_BYTES // 1_000_000} MB (an export's "
                            "is a few KB): not read")
    return gradescope_metadata(data)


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


def _gradescope_entry(path: Path, top: dict[str, _Upload], top_problem: str) -> Entry:
    """The submission folder ``path``, with its students and upload time from the download's
    metadata file (``top``; ``top_problem`` says why it could not be read), else from the
    folder's own; each problem on the way is a notice."""
    upload, source, problems = top.get(path.name), METADATA, []
    if upload is None:
        source = f"{path.name}/{METADATA}"
        try:
            upload = read_metadata(path / METADATA).get("")
        except MetadataError as exc:
            problems.append(f"Gradescope's {source} {exc}")
        if upload is None and top_problem:
            problems.insert(0, top_problem)
    upload = upload or _Upload()
    problems += [f"in Gradescope's {source}, {problem}"
                 for problem in upload.problems[:MAX_PROBLEMS]]
    if len(upload.problems) > MAX_PROBLEMS:
        problems.append(f"and {len(upload.problems) - MAX_PROBLEMS} more values of it are not "
                        "of the shape Gradescope writes")
    students = tuple(Student(s.get("name", "") or path.name, sid=s.get("sid", ""),
                             email=s.get("email", "")) for s in upload.students)
    if problems and not students:
        problems.append("no student of this submission is known from Gradescope's metadata: it "
                        "is named by its folder, with no id an LMS export could match")
    return Entry(path.name, students or (Student(path.name),), (path,),
                 submitted=_when(upload.created), uploaded=upload.created,
                 notices=tuple(problems))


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
    try:
        top, top_problem = read_metadata(folder / METADATA), ""
    except MetadataError as exc:
        top, top_problem = {}, f"Gradescope's {METADATA} {exc}"
    canvas: dict[str, list[Path]] = {}
    entries = []
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == METADATA:
            continue
        match = CANVAS.match(path.name) if path.is_file() else None
        if match:
            canvas.setdefault(f"{match['login']}_{match['uid']}", []).append(path)
        elif path.is_dir() and GRADESCOPE_FOLDER.match(path.name):
            entries.append(_gradescope_entry(path, top, top_problem))
        elif path.is_dir() or path.suffix.lower() in (".py", ".ipynb", ".zip"):
            entries.append(Entry(path.stem if path.is_file() else path.name,
                                 (Student(path.stem),), (path,)))
    entries += [_canvas_entry(key, paths) for key, paths in canvas.items()]
    return _unique(entries)


MAX_ID_BYTES = 120
"""The longest id, in UTF-8: the files named after it (``.<id>.json.XXXXXXXX.tmp``,
``<id>.notebook.html``...) must stay within the 255 bytes a file name may have."""


def _id_text(name: str) -> tuple[str, list[str]]:
    """``name`` as an id every file system and file format takes, and what was changed: a
    name that is not UTF-8 (as ``unzip`` leaves a Windows zip's) gets its stray bytes shown
    as U+FFFD, one over ``MAX_ID_BYTES`` is cut short."""
    text = shown(name)
    changes = [] if text == name else [
        "its name is not UTF-8: the bytes that are not are shown as \ufffd"]
    if len(text.encode("utf-8")) > MAX_ID_BYTES:
        text = text.encode("utf-8")[:MAX_ID_BYTES].decode("utf-8", "ignore")
        changes.append(f"its name is longer than {MAX_ID_BYTES} bytes: it is cut to {text!r}")
    return text, changes


def _as_id(entry: Entry) -> Entry:
    """``entry`` named by :func:`_id_text`, said in its notices.  (Its name is the id of
    every file of it the batch writes, and such a name stopped the whole batch.)"""
    name, changes = _id_text(entry.name)
    if not changes:
        return entry
    students = tuple(replace(s, name=name) if s.name == entry.name else s
                     for s in entry.students)
    return replace(entry, name=name, students=students,
                   renamed_from=_id_text(entry.renamed_from)[0],
                   notices=entry.notices + ("; ".join(changes),))


def _unique(entries: list[Entry]) -> list[Entry]:
    """The entries with names that are unique, and the same on every run over the folder.

    A file whose name (without its extension) another entry has too is named by its whole
    file name instead: ``carl/`` stays ``carl``, ``carl.py`` becomes ``carl.py``.  Should a
    name still be shared (a folder named like a Canvas student, ``carl.py`` beside
    ``carl.py.zip``), the later ones in file-name order get ``~2``, ``~3``...; so does a
    name ending like a notebook's page (``x.notebook``).  Each name is made an id
    (:func:`_as_id`) before the suffixes.
    """
    shared = Counter(e.name for e in entries)
    whole = [_as_id(replace(e, name=e.paths[0].name, renamed_from=e.name)
                    if shared[e.name] > 1 and not e.canvas and e.paths[0].is_file() else e)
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
