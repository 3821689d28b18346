"""`graspgrade batch`: a folder of submissions in parallel, resumable, into a gradebook.

The folder is read by :mod:`autograder.course.downloads` (one entry per submission; Canvas and
Gradescope exports regrouped per student, late flags and resubmitted versions kept).
Submissions are graded by worker processes forked from a server that has sympy and the
grader already imported, each grading one submission after another; a worker that crashes,
hangs or is killed costs only the row it was grading, and a fresh worker takes over.
Each finished row is recorded at once (``OUT/state/``, with a digest of the submission's
files, the grader, the reference and the TA's decisions about it) and the outputs are
rewritten atomically (every ``PUBLISH_EVERY_S`` while it runs, and at its end), so an
interrupted batch leaves a consistent gradebook (of every finished row after Ctrl-C, of
those of two seconds earlier after a kill) and a rerun grades only what is new or changed:
new files, or a new decision in ``OUT/overrides.toml``.

With a :class:`Shard` (``--shard K/N``) it grades only the submissions whose ids hash to that
share, and records in ``OUT/state/shard.json`` what :mod:`autograder.course.merge` needs to
put the N shards' outputs together as one batch's.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import multiprocessing
import multiprocessing.connection
import multiprocessing.forkserver
import os
import re
import shutil
import signal
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from autograder import __version__, quiet_libraries
from autograder.budget import wall_backstop
from autograder.authoring.assignment import Assignment, load_assignment
from autograder.authoring.cachekey import cache_key, is_cached
from autograder.course.downloads import Entry, canvas_original, discover, renames
from autograder.course.gradebook import Row, gradebook_csv, grades_json, summarise
from autograder.course.overrides import (
    LATE,
    Decision,
    Override,
    decisions,
    load_overrides,
    owners,
    signed,
)
from autograder.grading.pipeline import grade
from autograder.sandbox import FORKED_CPU, ForkServers, may_hold_notebooks, tree_cpu_s
from autograder.storage import scratch_folder, write_atomically

PINS = "overrides-pinned.json"  # in state/: the files each hand-written decision was made on
ORIGIN = "batch.json"  # in state/: the folder and assignment of the last run, for `review`
ROWS = "rows"  # in state/: one file per submission, so that no id can name the files above
VALUES = "values"  # in state/: one file per submission, its report's values for `review`
SUMMARY = "summary.sha256"  # in state/: a hash of what summary.html and .md show
SHARD = "shard.json"  # in state/: the share a `--shard` run grades, and of what
WORKER_GRACE_S = 120.0
JOBS_PER_WORKER = 50
"""How many submissions one worker process grades before a fresh one takes over (so that
what the caches of sympy and the reports hold stays bounded)."""
PUBLISH_EVERY_S = 2.0
"""While a batch runs, its gradebook and summary are written again at most this often (and
once at the end): every row is kept as it arrives, but rewriting the whole gradebook after
each of 10,000 rows would cost the batch more than grading them."""


def files_hash(entry: Entry) -> str:
    """A hash of the files graded for ``entry`` (their names and bytes), and nothing else:
    what a TA's decision about the submission was made on."""
    digest = hashlib.sha256()
    for root in entry.paths:
        files = [root] if root.is_file() else sorted(p for p in root.rglob("*") if p.is_file())
        for file in files:
            digest.update(os.fsencode(file.relative_to(root.parent)) + b"\0")  # (any name)
            try:
                digest.update(file.read_bytes())
            except OSError:
                digest.update(b"unreadable")
    return digest.hexdigest()


@dataclass(frozen=True)
class Job:
    """One submission to grade: the entry, its files' hash, the decisions that apply to it,
    and the digest of all three with the grader (a rerun regrades when it changes)."""

    entry: Entry
    files: str
    decisions: dict[str, Decision]
    digest: str


def job_for(entry: Entry, files: str, overrides: list[Override], grader_key: str,
            pins: dict[str, str]) -> Job:
    """The job for ``entry``, whose files hash to ``files``, with the decisions about it."""
    found = decisions(overrides, files, pins)
    digest = hashlib.sha256(json.dumps(
        [__version__, grader_key, files, [asdict(s) for s in entry.students],
         [entry.late, entry.uploaded, entry.notices],
         {q: [asdict(d.override), d.stale] for q, d in sorted(found.items())}]).encode())
    return Job(entry, files, found, digest.hexdigest())


def decision_names(entries: list[Entry]) -> dict[str, tuple[str, ...]]:
    """What a decision may call each entry: its id, the id it had before another entry took
    it, and its students as the gradebook shows them when that is an LMS's (with an id)
    and no other entry's too."""
    students = Counter(e.student for e in entries if any(s.ids for s in e.students))
    return {e.name: (e.name,) + ((e.renamed_from,) if e.renamed_from else ())
            + ((e.student,) if students[e.student] == 1 else ()) for e in entries}


def _students(entry: Entry) -> list[dict[str, str]]:
    """The entry's students as a row keeps them: each one's name and ids."""
    return [{"name": s.name, **s.ids} for s in entry.students]


def lay_out(entry: Entry, into: Path) -> Path:
    """The path to grade for ``entry``: itself, or a folder of a Canvas student's files."""
    if not entry.canvas:
        return entry.paths[0]
    folder = into / entry.name
    folder.mkdir(parents=True)
    for path in entry.paths:
        original = canvas_original(path)
        shutil.copyfile(path, folder / (original if original not in (".", "..") else path.name))
    return folder


@dataclass(frozen=True)
class Lateness:
    """Whether a submission is late, the points taken for it (None when a person must
    decide), the sentence that says so ("" for work on time), and what only staff read."""

    late: bool
    penalty: float | None
    notice: str
    staff_note: str = ""
    stale: bool = False  # a person's decision about it, made on other files


def lateness(entry: Entry, assignment: Assignment, decision: Decision | None = None
             ) -> Lateness:
    """How late ``entry`` is by a person's ``decision``, else by the late policy."""
    late, points, why = _policy_lateness(entry, assignment)
    if decision is None:
        return Lateness(late, points, why)
    o = decision.override
    who = signed(o.by, o.at)
    if decision.stale:
        return Lateness(late, points, why, f"a late-penalty decision by {who} "
                        f"({o.penalty:g} points) was made on other files and is not applied: "
                        "review it again", stale=True)
    return Lateness(True, o.penalty, f"Late: course staff decided to take {o.penalty:g} "
                    "points" + (f" ({o.comment})" if o.comment else ""),
                    f"the late penalty was decided by {who}, in place of the policy's "
                    + ("none" if points is None else f"{points:g}"))


def _policy_lateness(entry: Entry, assignment: Assignment) -> tuple[bool, float | None, str]:
    policy = assignment.late
    if policy.due and entry.uploaded is not None and entry.submitted is None:
        shown = f"{entry.uploaded!r}" if entry.uploaded else "not given"
        return entry.late, None, (f"The upload time ({shown}) cannot be read, so whether it "
                                  "is late is not known: decide by hand")
    late = entry.late or bool(policy.due and entry.submitted and entry.submitted > policy.due)
    if not late:
        return False, 0.0, ""
    fraction = policy.fraction(entry.late, entry.submitted)
    why = (f"submitted {entry.submitted.isoformat(' ', 'minutes')}, after the due time"
           if entry.submitted else "marked late by Canvas")
    if fraction is None:
        return True, None, (f"Late ({why}); the late policy takes points per day, but the "
                            "download does not say when it was handed in: decide by hand")
    points = round(fraction * assignment.max_score, 6)
    if points:
        return True, points, f"Late ({why}): the late policy takes {points:g} points"
    return True, 0.0, f"Late ({why}): " + ("the late policy takes no points" if policy.due or
                                           policy.flagged else "no late policy, no points taken")


# ----------------------------------------------------------------------------- shards

@dataclass(frozen=True)
class Shard:
    """Shard ``k`` of ``n``, counted from 1 (``--shard 1/3`` to ``3/3``): the submissions
    whose ids :func:`shard_of` puts there."""

    k: int
    n: int

    @classmethod
    def parse(cls, text: str) -> Shard:
        """``"2/3"`` as a shard; a ValueError that says what to write otherwise."""
        match = re.fullmatch(r"\s*(\d{1,6})\s*/\s*(\d{1,6})\s*", text)
        if not match or not 1 <= int(match[1]) <= int(match[2]):
            raise ValueError(f"{text!r} is not a shard: give K/N, shard K of N counted from 1 "
                             "(1/3, 2/3 and 3/3 share a batch three ways)")
        return cls(int(match[1]), int(match[2]))

    def __str__(self) -> str:
        return f"{self.k}/{self.n}"

    def holds(self, name: str) -> bool:
        """Whether the submission with id ``name`` is this shard's to grade."""
        return shard_of(name, self.n) == self.k


def shard_of(name: str, n: int) -> int:
    """The shard (1 to ``n``) of the submission with id ``name``: from the SHA-256 of the id,
    so the same on every machine, Python and run (Python's own ``hash`` of a string is
    salted per process).  A submission is one entry of the folder, so the versions a
    student handed in, and the files of a Canvas student, are always in one shard.

    >>> [shard_of(name, 3) for name in ("ann", "ben", "cat", "dan", "eve")]
    [3, 3, 1, 2, 3]
    """
    digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).digest()
    return int.from_bytes(digest[:8], "big") % n + 1


def download_digest(entries: list[Entry], files: dict[str, str]) -> str:
    """A hash of what a folder holds as the batch sees it: every entry's id, files,
    students and lateness.  Shards of one download agree on it."""
    return hashlib.sha256(json.dumps(
        [[e.name, files[e.name], [asdict(s) for s in e.students], e.late, e.uploaded,
          list(e.notices)] for e in entries]).encode()).hexdigest()


def decisions_digest(overrides: list[Override], pins: dict[str, str]) -> str:
    """A hash of the decisions of ``overrides.toml`` and the files each hand-written one is
    pinned to (its wording and comments aside): shards that apply the same decisions
    agree on it."""
    return hashlib.sha256(json.dumps(
        [[asdict(o), pins.get(o.key, "")] for o in overrides]).encode()).hexdigest()


@dataclass(frozen=True)
class ShardRecord:
    """What a ``--shard`` run records (``state/shard.json``) for a merge: its shard, the
    grader, the assignment's cache key, the download's and the decisions' hashes, its
    submissions (id -> the digest their rows must carry once graded), and what the whole
    batch's summary says that no share's rows do (the folder's renamed entries, the
    decisions naming no submission of it) and how many submissions the folder holds."""

    shard: str
    graspgrade: str
    assignment: str
    download: str
    decisions: str
    submissions: dict[str, str]
    total: int
    renamed: list[str]
    unmatched: list[dict]


def shard_record(out: Path) -> ShardRecord | None:
    """The record of the last ``--shard`` run into ``out``; None when it was none (or the
    record cannot be read)."""
    try:
        return ShardRecord(**json.loads((out / "state" / SHARD).read_text(encoding="utf-8")))
    except (OSError, ValueError, TypeError):
        return None


def read_pins(out: Path) -> dict[str, str]:
    """The files each hand-written decision in ``out/overrides.toml`` was first graded with
    (by the key of its decision; none when the record cannot be read)."""
    try:
        pins = json.loads((out / "state" / PINS).read_text(encoding="utf-8"))
        return {str(k): str(v) for k, v in pins.items()}
    except (OSError, ValueError, AttributeError):
        return {}


def kept_row(out: Path, name: str) -> Row | None:
    """The row a batch into ``out`` kept of the submission with id ``name`` (None when it
    kept none, or the record cannot be read)."""
    try:
        return Row(**json.loads((out / "state" / ROWS / f"{name}.json").read_text(
            encoding="utf-8")))
    except (OSError, ValueError, TypeError):
        return None


def write_origin(state: Path, folder: str, assignment: str | None,
                 shard: Shard | None = None) -> None:
    """Record the folder and assignment a batch grades (and its shard) for ``review``."""
    write_atomically(state / ORIGIN, json.dumps(
        {"folder": folder, "assignment": assignment}
        | ({"shard": str(shard)} if shard else {})))


@dataclass(frozen=True)
class LastRun:
    """What the last ``batch --out OUT`` graded: its folder, its assignment (None for the
    bundled one), and its shard (None for all of the folder)."""

    folder: Path
    assignment: Path | None
    shard: Shard | None = None


class BatchError(ValueError):
    """OUT's record of its last batch cannot be followed; the message says what to give."""


def last_run(out: Path) -> LastRun | None:
    """What the last batch into ``out`` recorded; None when OUT holds no readable record."""
    try:
        origin = json.loads((out / "state" / ORIGIN).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not (isinstance(origin, dict) and isinstance(origin.get("folder"), str)
            and isinstance(origin.get("assignment"), (str, type(None)))):
        return None
    try:
        shard = Shard.parse(origin["shard"]) if isinstance(origin.get("shard"), str) else None
    except ValueError:
        return None
    return LastRun(Path(origin["folder"]),
                   Path(origin["assignment"]) if origin["assignment"] else None, shard)


def assignment_for(out: Path, given: Path | None) -> tuple[Path | None, str]:
    """The assignment a batch into ``out`` grades against (``given``, else the one the
    folder was graded with last time), and a note for the TA about that choice ("" when
    there is nothing to say)."""
    before = last_run(out)
    if before is None:
        if given is None and (out / "state" / ORIGIN).exists():
            raise BatchError(f"{out / 'state' / ORIGIN} (which assignment {out} was graded "
                             "with) is damaged: give --assignment, the one it was graded with")
        return given, ""
    if given is None:
        if before.assignment is None:
            return None, ""
        if not before.assignment.is_file():
            raise BatchError(f"{out} was graded against {before.assignment}, which is gone: "
                             "give --assignment (a toml, its folder or a bundled name)")
        return before.assignment, (f"grading against {before.assignment}, as the last batch "
                                   f"into {out} did (--assignment to change)")
    if before.assignment != given.resolve():
        last = before.assignment or "the bundled assignment"
        return given, f"{out} was graded against {last} last time; now against {given}"
    return given, ""


# ----------------------------------------------------------------------------- one worker

def _notebook_pages(report, folder: Path) -> tuple[tuple[str, str], ...]:
    """Write each notebook of ``report`` as it ran (``<submission>.notebook.html``, then
    ``.notebook2.html``...) into ``folder``, in place of an earlier run's pages; returns
    (what, link) for the report."""
    # (here, not at the top: it imports sympy, 0.3 s every command would spend at start;
    # a batch's workers have it preloaded)
    from autograder.report.notebook_page import notebook_html

    def page(n: int) -> str:
        return f"{report.submission}.notebook{n if n > 1 else ''}.html"

    n = 1
    while (folder / page(n)).exists():
        (folder / page(n)).unlink()
        n += 1
    pages = []
    for run in report.runs:
        if run.executed is not None:
            name = page(len(pages) + 1)
            write_atomically(folder / name, notebook_html(run.executed,
                                                          f"{report.submission}: {run.file}"))
            pages.append((f"The notebook {run.file} as it ran", name))
    return tuple(pages)


def _row_of(report, job: Job, late: Lateness) -> Row:
    # (here, not at the top: it imports sympy, 0.3 s every command would spend at start;
    # a batch's workers have it preloaded)
    from autograder.report.model import override_json

    verdicts = [q.verdict for q in report.questions]
    status = ("needs-review" if "needs-review" in verdicts
              else "error" if report.errors else "graded")
    questions = {}
    for q in report.questions:
        questions[q.question.id] = {"score": q.score, "verdict": q.verdict,
                                    "mistakes": list(q.mistakes)}
        if q.override is not None:
            questions[q.question.id]["override"] = override_json(q)
    entry = job.entry
    return Row(entry.name, entry.student, report.score, report.max_score, status, questions,
               [f"{e.file}: {e.kind}" for e in report.errors], job.digest,
               students=_students(entry), late=late.late,
               penalty=late.penalty, notices=list(report.notices)
               + ([late.staff_note] if late.staff_note else []), files=job.files,
               stale=[q.question.id for q in report.questions if q.override and
                      q.override.stale] + (["late penalty"] if late.stale else []))


def _workers_context():
    """The start method of workers: multiprocessing's fork server, with the grader imported,
    started now, so that it imports while the batch does what comes before grading."""
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([
        "autograder.grading.pipeline", "autograder.grading.bind",
        "autograder.grading.verdicts", "autograder.grading.trace", "autograder.report.model",
        "autograder.report.render", "autograder.judging.reference_truth",
        "autograder.authoring.catalogue", "autograder.sandbox.notebooks",
        "autograder.report.notebook_page", "nbconvert"])
    multiprocessing.forkserver.ensure_running()
    return context


def grade_entry(job: Job, out: Path, assignment: Assignment, catalogue,
                servers: tuple) -> Row:
    """Grade one submission (``servers``: the addresses of the fork servers of scripts and
    of kernels), write its reports, and return its row.

    The reports are the TA's (``reports/``: expected answers shown, the executed notebooks
    beside them) and the student's (``feedback/``: the student view)."""
    from autograder.report.mathml import printing_once
    from autograder.report.render import write_reports

    entry = job.entry
    with scratch_folder("graspgrade-batch-") as scratch:
        report = grade(lay_out(entry, Path(scratch)), assignment, reveal=True,
                       catalogue=catalogue, jobs=1, fork_server=servers[0],
                       kernel_server=servers[1])
    late = lateness(entry, assignment, job.decisions.get(LATE))
    report = replace(report, submission=entry.name,
                     notices=tuple(entry.notices) + report.notices
                     + ((late.notice,) if late.notice else ())).decided(job.decisions)
    pages = _notebook_pages(report, out / "reports")
    with printing_once():  # the feedback shows the report's values again
        write_reports(replace(report, pages=pages), out / "reports", ("html", "md", "json"))
        write_atomically(out / "state" / VALUES / f"{entry.name}.json",
                         json.dumps(report.values()))
        write_reports(report.student_view(), out / "feedback", ("html", "md"))
    return _row_of(report, job, late)


def serve_jobs(jobs, forked_cpu, out: Path, assignment_path: str | None,
               scratch_root: str) -> None:
    """Worker body: grade the jobs that come over ``jobs`` (each with the fork servers'
    addresses), one after another, answering each with its row, until it receives None;
    the CPU time of the runs it has forked from the servers is kept in ``forked_cpu``.

    The assignment and its catalogue are loaded once, and the caches of sympy and of the
    report templates warm up over the first submissions, for all the others.  Temporary
    folders go under ``scratch_root``, which the batch removes at the end, so that a worker
    killed midway leaves nothing behind."""
    # (here, not at the top: it imports sympy, 0.3 s every command would spend at start;
    # a batch's workers have it preloaded)
    from autograder.authoring.catalogue import load_catalogue

    quiet_libraries()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when workers stop
    tempfile.tempdir = scratch_root
    FORKED_CPU.shared = forked_cpu
    assignment = load_assignment(Path(assignment_path) if assignment_path else None)
    catalogue = load_catalogue(assignment)
    while (asked := jobs.recv()) is not None:
        job, servers = asked
        jobs.send(asdict(grade_entry(job, out, assignment, catalogue, servers)))


class _Worker:
    """A process of :func:`serve_jobs`, and the job it was last given."""

    def __init__(self, context, out: Path, assignment_path: str | None,
                 scratch_root: str) -> None:
        self.line, far_end = context.Pipe()
        self.forked_cpu = context.Value("d", 0.0, lock=False)
        self.process = context.Process(
            target=serve_jobs, name="graspgrade worker", daemon=True,
            args=(far_end, self.forked_cpu, out, assignment_path, scratch_root))
        self.process.start()
        far_end.close()
        self.job: Job | None = None
        self.graded = 0
        self.started = self.cpu_before = 0.0

    def give(self, job: Job, servers: tuple) -> None:
        self.job, self.started = job, time.monotonic()
        self.cpu_before = self._cpu()  # what the jobs before it used
        self.line.send((job, servers))

    def cpu_s(self) -> float:
        """The CPU time its job has used so far: its own, its children's (a kernel started
        afresh) and its runs' that were forked from the servers."""
        return self._cpu() - self.cpu_before

    def _cpu(self) -> float:
        return tree_cpu_s(self.process.pid) + self.forked_cpu.value

    def answer(self) -> Row | None:
        """The row of its job, if it sent one whole."""
        try:
            return Row(**self.line.recv()) if self.line.poll() else None
        except (EOFError, OSError, TypeError, ValueError):
            return None

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.process.kill()
        else:
            try:
                self.line.send(None)
            except OSError:
                pass
        self.process.join()
        self.line.close()


# ----------------------------------------------------------------------------- the batch

@dataclass
class Progress:
    """What the caller's progress display needs after each finished submission."""

    total: int
    done: int = 0
    failed: int = 0
    skipped: int = 0
    renamed: list[str] = field(default_factory=list)  # renames(): shown before grading starts

    @property
    def to_grade(self) -> int:
        """The submissions this run grades: all but those unchanged since the last run."""
        return self.total - self.skipped

    @property
    def graded(self) -> int:
        """The submissions this run has graded so far (the unchanged ones are not graded)."""
        return self.done - self.skipped


class Batch:
    """Grade ``folder`` into ``out``; ``on_progress`` is called after every submission.

    The TA's decisions in ``out/overrides.toml`` are read (and checked) when the batch is
    made, so that a mistyped file stops it before anything is graded."""

    def __init__(self, folder: Path, out: Path, assignment: Assignment, *, jobs: int,
                 force: bool = False, assignment_path: Path | None = None,
                 shard: Shard | None = None) -> None:
        self.folder, self.out, self.assignment, self.shard = folder, out, assignment, shard
        self.jobs, self.force = max(1, jobs), force
        self.assignment_path = str(Path(assignment_path).resolve()) if assignment_path else None
        self.state = out / "state"
        self.kept = self.state / ROWS
        self.overrides = load_overrides(out, assignment)
        self.unmatched: list[Override] = []  # decisions naming no submission of the folder
        self._read: dict[str, Row] = {}  # the kept rows read or written by this run

    # rows kept between runs ------------------------------------------------------------
    def _stored(self, name: str) -> Row | None:
        if name not in self._read:
            row = kept_row(self.out, name)
            if row is None:
                return None
            self._read[name] = row
        return self._read[name]

    def _store(self, row: Row) -> None:
        write_atomically(self.kept / f"{row.submission}.json", json.dumps(asdict(row)))
        self._read[row.submission] = row

    def rows(self, entries: list[Entry]) -> list[Row]:
        return self.rows_named([e.name for e in entries])

    def rows_named(self, names: list[str]) -> list[Row]:
        """The rows kept of the submissions with ids ``names``."""
        return [r for r in map(self._stored, names) if r is not None]

    def forget_feedback(self, names: list[str]) -> None:
        """Take the student copies of submissions other than ``names`` (those no longer in
        the folder, or in another shard) out of ``feedback/``, which is handed back as it
        is."""
        wanted = {f"{name}.{suffix}" for name in names for suffix in ("html", "md")}
        try:
            copies = list((self.out / "feedback").iterdir())
        except OSError:
            return
        for copy in copies:
            if copy.name not in wanted and copy.suffix in (".html", ".md"):
                copy.unlink(missing_ok=True)

    # the run ---------------------------------------------------------------------------
    def run(self, on_progress: Callable[[Progress, Row | None], None] = lambda p, r: None,
            before_grading: Callable[[], None] = lambda: None
            ) -> tuple[list[Entry], Progress, bool]:
        """Grade what is new or changed; returns the entries (of a shard: its share), the
        tally, and whether the batch was interrupted (Ctrl-C) before it finished.
        ``before_grading`` is called once there is something to grade, before it starts.

        A rerun with nothing new imports no sympy: what changed is decided from files and
        hashes, and the summary is drawn again only when what it shows changed."""
        key = cache_key(self.assignment)
        entries = discover(self.folder)
        write_origin(self.state, str(self.folder.resolve()), self.assignment_path, self.shard)
        share = [e for e in entries if self.shard is None or self.shard.holds(e.name)]
        mine = [e.name for e in share]
        chosen = set(mine)
        renamed = renames(entries)
        progress = Progress(len(share), renamed=renamed)
        pins = read_pins(self.out)
        files = {e.name: files_hash(e) for e in entries}
        names = decision_names(entries)
        owned, self.unmatched = owners(
            self.overrides, {e.name: (names[e.name], files[e.name]) for e in entries}, pins)
        self.forget_feedback(mine)
        todo, digests = [], {}
        for entry in entries:  # (every entry, so that every shard pins decisions alike)
            job = job_for(entry, files[entry.name], owned[entry.name], key, pins)
            if entry.name not in chosen:
                continue
            digests[entry.name] = job.digest
            stored = self._stored(entry.name)
            if not self.force and stored and stored.complete and stored.hash == job.digest \
                    and (self.out / "reports" / f"{entry.name}.json").exists():
                progress.skipped += 1
                progress.done += 1
                continue
            todo.append(job)
        write_atomically(self.state / PINS, json.dumps(pins, indent=1, sort_keys=True))
        self._record_shard(entries, files, digests, renamed, key, pins)
        if todo:
            before_grading()
        on_progress(progress, None)
        interrupted = False
        published = time.monotonic()
        try:
            for row in self._grade_all(todo):
                self._store(row)
                progress.done += 1
                progress.failed += bool(row.errors)
                if time.monotonic() - published >= PUBLISH_EVERY_S:
                    self.publish(mine, renamed)
                    published = time.monotonic()
                on_progress(progress, row)
        except KeyboardInterrupt:
            interrupted = True
        self.publish(mine, renamed)
        return share, progress, interrupted

    def _record_shard(self, entries: list[Entry], files: dict[str, str],
                      digests: dict[str, str], renamed: list[str], key: str,
                      pins: dict[str, str]) -> None:
        """Write ``state/shard.json`` for a shard (before it grades anything, so that a
        shard stopped midway is known to be unfinished); remove it for a whole batch."""
        if self.shard is None:
            (self.state / SHARD).unlink(missing_ok=True)
            return
        record = ShardRecord(str(self.shard), __version__, key, download_digest(entries, files),
                             decisions_digest(self.overrides, pins), digests, len(entries),
                             renamed, [asdict(o) for o in self.unmatched])
        write_atomically(self.state / SHARD, json.dumps(asdict(record), indent=1))

    def _grade_all(self, todo: list[Job]) -> Iterator[Row]:
        """The rows of ``todo``, graded with a fork server of scripts, and one of notebook
        kernels when a submission may hold a notebook."""
        if not todo:
            return
        packages = self.assignment.limits.packages
        with contextlib.ExitStack() as held:
            servers = held.enter_context(ForkServers(packages, notebooks=may_hold_notebooks(
                path for job in todo for path in job.entry.paths)))
            scratch_root = held.enter_context(scratch_folder("graspgrade-batch-"))
            context = _workers_context()
            if not is_cached(self.assignment):  # built once, before the workers need it
                # (imported here: sympy, 0.5 s that a warm cache need not spend)
                from autograder.authoring.catalogue import load_catalogue

                load_catalogue(self.assignment)
            yield from self._grade_with(todo, context, servers, scratch_root)

    def _grade_with(self, todo: list[Job], context,
                    servers: ForkServers, scratch_root: str) -> Iterator[Row]:
        """Grade ``todo`` on at most ``jobs`` worker processes, each grading one submission
        after another (a fresh one after :data:`JOBS_PER_WORKER`, or after one died or was
        stopped); yields each row as it comes."""
        limit = self.assignment.limits
        budget = WORKER_GRACE_S + max(limit.time_s, limit.notebook_s) * 4  # of CPU time
        wall = wall_backstop(budget)
        waiting = list(todo)
        idle: list[_Worker] = []
        busy: list[_Worker] = []
        try:
            while waiting or busy:
                while waiting and len(busy) < self.jobs:
                    worker = idle.pop() if idle else None
                    if worker is None or not worker.process.is_alive():
                        if worker is not None:  # died while it waited
                            worker.stop(kill=True)
                        worker = _Worker(context, self.out, self.assignment_path,
                                         scratch_root)
                    worker.give(waiting.pop(0), servers.addresses())
                    busy.append(worker)
                ready = multiprocessing.connection.wait(
                    [w.line for w in busy] + [w.process.sentinel for w in busy], timeout=1.0)
                for worker in list(busy):
                    late = (time.monotonic() - worker.started > wall
                            or worker.cpu_s() > budget)
                    if not late and worker.line not in ready \
                            and worker.process.sentinel not in ready:
                        continue
                    busy.remove(worker)
                    row = None if late else worker.answer()
                    worker.graded += 1
                    if row is not None and worker.process.is_alive() \
                            and worker.graded < JOBS_PER_WORKER:
                        idle.append(worker)
                    else:
                        worker.stop(kill=row is None)
                    yield row or self._failed(worker, late)
        finally:
            for worker in busy:
                worker.stop(kill=True)
            for worker in idle:
                worker.stop()

    def _failed(self, worker: _Worker, late: bool) -> Row:
        """The error row of a job whose worker died, or was stopped for taking too long."""
        why = ("took too long (more than its budget of computing time) and was stopped"
               if late else
               f"its grader process died (exit code {worker.process.exitcode})")
        entry = worker.job.entry
        return Row(entry.name, entry.student, 0.0, self.assignment.max_score, "error",
                   {q.id: {"score": 0.0, "verdict": "error", "mistakes": []}
                    for q in self.assignment.questions}, [f"grading {why}"], worker.job.digest,
                   complete=False, students=_students(entry))

    # outputs ---------------------------------------------------------------------------
    def publish(self, names: list[str], renamed: list[str]) -> None:
        """gradebook.csv, grades.json and the summary, from the rows kept so far of the
        submissions ``names`` (``renamed``: the folder's renamed entries, as
        :func:`renames` says them).  The summary is drawn again only when what it shows
        changed (or with ``force``): drawing it imports sympy and jinja2, most of a rerun's
        time when nothing is new."""
        rows = self.rows_named(names)
        write_atomically(self.out / "gradebook.csv", gradebook_csv(rows, self.assignment))
        write_atomically(self.out / "grades.json", grades_json(rows, self.assignment))
        summary = summarise(rows, self.assignment, renamed, self.unmatched)
        drawn = hashlib.sha256(json.dumps([__version__, summary], sort_keys=True,
                                          default=asdict).encode()).hexdigest()
        pages = [self.out / f"summary.{suffix}" for suffix in ("html", "md")]
        try:
            unchanged = (self.state / SUMMARY).read_text(encoding="utf-8") == drawn
        except OSError:
            unchanged = False
        if unchanged and not self.force and all(page.is_file() for page in pages):
            return
        # (here, not at the top: it imports sympy, 0.3 s every command would spend at start)
        from autograder.report.render import render

        for page in pages:
            write_atomically(page, render(f"batch/{page.name}.j2", **summary))
        write_atomically(self.state / SUMMARY, drawn)
