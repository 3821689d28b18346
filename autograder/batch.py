"""`graspgrade batch`: a folder of submissions in parallel, resumable, into a gradebook.

Each entry of the folder is one submission (a .py, an .ipynb, a folder or a .zip), except
for two export layouts that are regrouped per student:

- Canvas names every file ``name_[late_]userid_submissionid_original.py``; the files of one
  user become one submission, named after the student;
- Gradescope exports one ``submission_NNN/`` folder per submission, with the students'
  names in a ``submission_metadata.yml`` (top-level, or inside each folder).

Every submission is graded in its own worker process, forked from a server that has sympy
and the grader already imported; a worker that crashes, hangs or is killed costs its own row
only.  Each finished row is recorded at once (``DIR/state/``, with the submission's content
hash) and the gradebook is rewritten atomically, so an interrupted batch leaves a consistent
gradebook and a rerun grades only what is new or changed.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import multiprocessing.connection
import re
import shutil
import signal
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from autograder import __version__
from autograder.assignment import Assignment
from autograder.safetext import csv_text
from autograder.storage import scratch_folder, write_atomically

CANVAS = re.compile(r"^(?P<name>[a-z0-9]+)_(?:late_)?(?P<uid>\d+)_(?P<sid>\d+)_(?P<file>.+)$",
                    re.I)
GRADESCOPE_FOLDER = re.compile(r"^submission_\d+$")
WORKER_GRACE_S = 120.0


@dataclass(frozen=True)
class Entry:
    """One submission of a batch: its name (the submission's id: its state row, reports and
    gradebook row), its student, the paths it is made of, and the name it would have had
    if another entry had not had it too."""

    name: str
    student: str
    paths: tuple[Path, ...]
    renamed_from: str = ""

    @property
    def canvas(self) -> bool:
        return len(self.paths) > 1 or (self.paths[0].is_file()
                                       and bool(CANVAS.match(self.paths[0].name)))

    @property
    def origin(self) -> str:
        """What the entry is in the batch folder: ``carl.py``, ``carl/``, Canvas files."""
        if self.canvas:
            return f"the Canvas files of {self.student}"
        return self.paths[0].name + ("/" if self.paths[0].is_dir() else "")


@dataclass
class Row:
    """One line of the gradebook."""

    submission: str
    student: str
    total: float
    max: float
    status: str  # graded | error | needs-review
    questions: dict[str, dict] = field(default_factory=dict)  # id -> {score, verdict, mistakes}
    errors: list[str] = field(default_factory=list)
    hash: str = ""
    complete: bool = True  # False when the grader itself failed: a rerun grades it again


# ----------------------------------------------------------------------------- discovery

def _gradescope_names(text: str) -> dict[str, str]:
    """Submission folder -> "Name (sid)" from a Gradescope submission_metadata.yml."""
    names: dict[str, list[str]] = {}
    current = None
    for line in text.splitlines():
        folder = re.match(r"^(submission_\d+):\s*$", line)
        if folder:
            current = folder.group(1)
            continue
        name = re.search(r":name:\s*['\"]?(.+?)['\"]?\s*$", line)
        sid = re.search(r":sid:\s*['\"]?(.+?)['\"]?\s*$", line)
        key = current or ""
        if name:
            names.setdefault(key, []).append(name.group(1))
        elif sid and names.get(key):
            names[key][-1] += f" ({sid.group(1)})"
    return {k: ", ".join(v) for k, v in names.items()}


def discover(folder: Path) -> list[Entry]:
    """The submissions in ``folder``, one entry each."""
    top = _gradescope_names(_read(folder / "submission_metadata.yml"))
    canvas: dict[str, list[Path]] = {}
    students: dict[str, str] = {}
    entries = []
    for path in sorted(folder.iterdir()):
        if path.name.startswith(".") or path.name == "submission_metadata.yml":
            continue
        match = CANVAS.match(path.name) if path.is_file() else None
        if match:
            key = f"{match['name']}_{match['uid']}"
            canvas.setdefault(key, []).append(path)
            students[key] = f"{match['name']} ({match['uid']})"
        elif path.is_dir() and GRADESCOPE_FOLDER.match(path.name):
            own = _gradescope_names(_read(path / "submission_metadata.yml")).get("", "")
            entries.append(Entry(path.name, top.get(path.name) or own or path.name, (path,)))
        elif path.is_dir() or path.suffix.lower() in (".py", ".ipynb", ".zip"):
            entries.append(Entry(path.stem if path.is_file() else path.name, path.stem, (path,)))
    entries += [Entry(key, students[key], tuple(paths)) for key, paths in canvas.items()]
    return _unique(entries)


def _unique(entries: list[Entry]) -> list[Entry]:
    """The entries with names that are unique, and the same on every run over the folder.

    A file whose name (without its extension) another entry has too is named by its whole
    file name instead: ``carl/`` stays ``carl``, ``carl.py`` becomes ``carl.py``.  Should a
    name still be shared (a folder named like a Canvas student, ``carl.py`` beside
    ``carl.py.zip``), the later ones in file-name order get ``~2``, ``~3``...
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
        while name in taken or (name != entry.name and name in names):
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


def content_hash(entry: Entry, grader_key: str) -> str:
    """A hash of everything the grade depends on: the files, the grader and the reference."""
    digest = hashlib.sha256(f"{__version__}\0{grader_key}\0".encode())
    for root in entry.paths:
        files = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for file in files:
            digest.update(str(file.relative_to(root.parent)).encode() + b"\0")
            try:
                digest.update(file.read_bytes())
            except OSError:
                digest.update(b"unreadable")
    return digest.hexdigest()


def _canvas_original(path: Path) -> str:
    match = CANVAS.match(path.name)
    return match["file"] if match else path.name


def lay_out(entry: Entry, into: Path) -> Path:
    """The path to grade for ``entry``: itself, or a folder of a Canvas student's files."""
    if len(entry.paths) == 1 and not CANVAS.match(entry.paths[0].name):
        return entry.paths[0]
    folder = into / entry.name
    folder.mkdir(parents=True)
    for path in entry.paths:
        shutil.copyfile(path, folder / _canvas_original(path))
    return folder


# ----------------------------------------------------------------------------- one worker

def _row_of(report, entry: Entry, digest: str) -> Row:
    verdicts = [q.verdict for q in report.questions]
    status = ("needs-review" if "needs-review" in verdicts
              else "error" if report.errors else "graded")
    return Row(entry.name, entry.student, report.score, report.max_score, status,
               {q.question.id: {"score": q.score, "verdict": q.verdict,
                                "mistakes": list(q.mistakes)} for q in report.questions},
               [f"{e.file}: {e.kind}" for e in report.errors], digest)


def grade_entry(entry: Entry, digest: str, out: Path, assignment_path: str | None,
                fork_server, results, scratch_root: str) -> None:
    """Worker body: grade one submission, write its reports, send its row back.

    Its temporary folders go under ``scratch_root``, which the batch removes at the end, so
    that a worker killed midway leaves nothing behind."""
    from autograder.assignment import load_assignment
    from autograder.expected import load_expected
    from autograder.pipeline import grade
    from autograder.render import write_reports

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when workers stop
    tempfile.tempdir = scratch_root
    assignment = load_assignment(Path(assignment_path) if assignment_path else None)
    with scratch_folder("graspgrade-batch-") as scratch:
        report = grade(lay_out(entry, Path(scratch)), assignment, reveal=True,
                       expected=load_expected(assignment), jobs=1, fork_server=fork_server)
    report = replace(report, submission=entry.name)
    write_reports(report, out / "reports", ("html", "md", "json"))
    results.send(asdict(_row_of(report, entry, digest)))


# ----------------------------------------------------------------------------- the batch

@dataclass
class Progress:
    """What the caller's progress display needs after each finished submission."""

    total: int
    done: int = 0
    failed: int = 0
    skipped: int = 0
    renamed: list[str] = field(default_factory=list)  # renames(): shown before grading starts


class Batch:
    """Grade ``folder`` into ``out``; ``on_progress`` is called after every submission."""

    def __init__(self, folder: Path, out: Path, assignment: Assignment, *, jobs: int,
                 force: bool = False, assignment_path: Path | None = None) -> None:
        self.folder, self.out, self.assignment = folder, out, assignment
        self.jobs, self.force = max(1, jobs), force
        self.assignment_path = str(assignment_path) if assignment_path else None
        self.state = out / "state"

    # rows kept between runs ------------------------------------------------------------
    def _stored(self, name: str) -> Row | None:
        try:
            return Row(**json.loads((self.state / f"{name}.json").read_text(encoding="utf-8")))
        except (OSError, ValueError, TypeError):
            return None

    def _store(self, row: Row) -> None:
        write_atomically(self.state / f"{row.submission}.json", json.dumps(asdict(row)))

    def rows(self, entries: list[Entry]) -> list[Row]:
        return [r for r in (self._stored(e.name) for e in entries) if r is not None]

    # the run ---------------------------------------------------------------------------
    def run(self, on_progress: Callable[[Progress, Row | None], None] = lambda p, r: None
            ) -> tuple[list[Entry], Progress, bool]:
        """Grade what is new or changed; returns the entries, the tally, and whether the
        batch was interrupted (Ctrl-C) before it finished."""
        from autograder.expected import cache_key, load_expected

        load_expected(self.assignment)  # build the cache once, before the workers need it
        key = cache_key(self.assignment)
        entries = discover(self.folder)
        progress = Progress(len(entries), renamed=renames(entries))
        todo = []
        for entry in entries:
            digest = content_hash(entry, key)
            stored = self._stored(entry.name)
            if not self.force and stored and stored.complete and stored.hash == digest and \
                    (self.out / "reports" / f"{entry.name}.json").exists():
                progress.skipped += 1
                progress.done += 1
                continue
            todo.append((entry, digest))
        on_progress(progress, None)
        interrupted = False
        try:
            for row in self._grade_all(todo):
                self._store(row)
                progress.done += 1
                progress.failed += row.status == "error"
                self.write_outputs(entries)
                on_progress(progress, row)
        except KeyboardInterrupt:
            interrupted = True
        self.write_outputs(entries)
        return entries, progress, interrupted

    def _grade_all(self, todo: list[tuple[Entry, str]]) -> Iterator[Row]:
        if not todo:
            return
        from autograder.run import ForkServer

        with ForkServer() as scripts, \
                scratch_folder("graspgrade-batch-") as scratch_root:
            yield from self._grade_with(todo, scripts, scratch_root)

    def _grade_with(self, todo: list[tuple[Entry, str]], scripts, scratch_root: str
                    ) -> Iterator[Row]:
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["autograder.pipeline", "autograder.bind",
                                        "autograder.score", "autograder.render",
                                        "autograder.expected", "autograder.notebooks"])
        limit = self.assignment.limits
        budget = WORKER_GRACE_S + max(limit.time_s, limit.notebook_s) * 4
        waiting = list(todo)
        running: dict = {}
        try:
            while waiting or running:
                while waiting and len(running) < self.jobs:
                    entry, digest = waiting.pop(0)
                    receive, send = context.Pipe(duplex=False)
                    worker = context.Process(
                        target=grade_entry, name=f"grade {entry.name}", daemon=True,
                        args=(entry, digest, self.out, self.assignment_path,
                              scripts.live_address(), send, scratch_root))
                    worker.start()
                    send.close()
                    running[worker.sentinel] = (worker, receive, entry, digest,
                                                time.monotonic())
                ready = multiprocessing.connection.wait(list(running), timeout=1.0)
                for sentinel in list(running):
                    worker, receive, entry, digest, started = running[sentinel]
                    late = time.monotonic() - started > budget
                    if sentinel not in ready and not late:
                        continue
                    del running[sentinel]
                    yield self._collect(worker, receive, entry, digest, late)
        finally:
            for worker, receive, *_ in running.values():
                worker.kill()
                worker.join()
                receive.close()

    def _collect(self, worker, receive, entry: Entry, digest: str, late: bool) -> Row:
        row = None
        if receive.poll():
            try:
                row = Row(**receive.recv())
            except (EOFError, TypeError, ValueError):
                row = None
        if late:
            worker.kill()
        worker.join()
        receive.close()
        if row is not None:
            return row
        why = ("took too long and was stopped" if late else
               f"its grader process died (exit code {worker.exitcode})")
        return Row(entry.name, entry.student, 0.0, self.assignment.max_score, "error",
                   {q.id: {"score": 0.0, "verdict": "error", "mistakes": []}
                    for q in self.assignment.questions}, [f"grading {why}"], digest,
                   complete=False)

    # outputs ---------------------------------------------------------------------------
    def write_outputs(self, entries: list[Entry]) -> None:
        rows = self.rows(entries)
        write_atomically(self.out / "gradebook.csv", gradebook_csv(rows, self.assignment))
        summary = summarise(rows, self.assignment, renames(entries))
        from autograder.render import render

        for suffix in ("html", "md"):
            write_atomically(self.out / f"summary.{suffix}",
                             render(f"batch/summary.{suffix}.j2", **summary))


def gradebook_csv(rows: list[Row], assignment: Assignment) -> str:
    ids = [q.id for q in assignment.questions]
    table = [["submission", "student", "total", "max",
              *[f"{i} {kind}" for i in ids for kind in ("score", "verdict")], "status"]]
    for row in sorted(rows, key=lambda r: r.submission):
        cells = []
        for qid in ids:
            q = row.questions.get(qid, {"score": 0, "verdict": "missing"})
            cells += [float(q["score"]), q["verdict"]]
        table.append([row.submission, row.student, float(row.total), float(row.max), *cells,
                      row.status])
    return csv_text(table)


VERDICT_ORDER = ("correct", "partial", "incorrect", "missing", "error", "needs-review")


def summarise(rows: list[Row], assignment: Assignment, renamed: Iterable[str] = ()) -> dict:
    """The numbers behind the class summary (the template draws them); ``renamed`` are the
    :func:`renames` of the batch's entries."""
    maximum = assignment.max_score or 1
    bins = [0] * 10
    for row in rows:
        bins[min(9, int(10 * row.total / maximum))] += 1
    per_question = []
    for q in assignment.questions:
        counts = {v: 0 for v in VERDICT_ORDER}
        for row in rows:
            counts[row.questions.get(q.id, {}).get("verdict", "missing")] += 1
        per_question.append({"id": q.id, "title": q.title, "counts": counts})
    mistakes: dict[tuple[str, str], list[str]] = {}
    for row in rows:
        for qid, q in row.questions.items():
            for code in q.get("mistakes", []):
                mistakes.setdefault((qid, code), []).append(row.submission)
    common = sorted(({"question": qid, "code": code, "count": len(names), "submissions": names,
                      "sentence": assignment.mistakes.get(code, code)}
                     for (qid, code), names in mistakes.items()),
                    key=lambda m: (-m["count"], m["question"], m["code"]))
    scores = sorted(r.total for r in rows)
    return {
        "title": assignment.title, "rows": sorted(rows, key=lambda r: r.submission),
        "max_score": maximum, "bins": bins, "peak": max(bins + [1]),
        "per_question": per_question, "verdicts": VERDICT_ORDER, "mistakes": common,
        "review": [r for r in rows if r.status == "needs-review"],
        "errors": [r for r in rows if r.status == "error"],
        "renamed": list(renamed),
        "mean": sum(scores) / len(scores) if scores else 0.0,
        "median": scores[len(scores) // 2] if scores else 0.0,
    }
