"""Stage 1 of grading, run: execute each file of a submission in its own sandboxed child.

A submission is a .py file, a folder, or a .zip.  Each of its scripts runs in a fresh
temporary copy of the submission (so helper modules and data files work, and one file cannot
disturb another) as ``python -I -S autograder/sandbox/inside/harness.py``: no stdin, a
scrubbed environment, its own process group (all its processes, found from here, killed
afterwards: :func:`~autograder.sandbox.ending.end_run`), a time limit enforced twice (an
alarm inside, a kill outside), memory and file-size limits, output kept up to a cap and the
rest counted, and a ``sys.path`` that holds the standard library and the installed
third-party packages but not the grader's own.  Values come back over a private pipe
through :mod:`autograder.sandbox.inside.codec`.

On the portable path (:mod:`autograder.sandbox.platform`) a script is a plain subprocess of
a fresh interpreter (never forked from a server), in a process group of its own where the
platform has them, killed with it, and its values come back through a file of the run's.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from autograder.authoring.assignment import Limits
from autograder.budget import wall_backstop
from autograder.sandbox.ending import (FORKED_CPU, KILL_GRACE_S, end_run, new_process_group,
                                       tree_cpu_s)
from autograder.sandbox.forking import ForkedChild, ForkServerAddress
from autograder.sandbox.launch import (HARNESS, STARTED, preloads, sandbox_config,
                                       sandbox_environment)
from autograder.sandbox.platform import this_platform
from autograder.sandbox.results import (MAX_DOCUMENT_BYTES, MAX_TEXT, Capture, Decoder, Figure,
                                        FigureRoom, FileRun, Refusal, RunError, Text, Value,
                                        figures, refusals)
from autograder.sandbox.sections import (MAX_PROSE, Headings, comments, script_sections,
                                         sections)
from autograder.sandbox.submission import Submission, python_text
from autograder.storage import scratch_folder

RESULTS_CAP = 64 * 1024 * 1024  # bytes of a run's values read (the child sends 32 MB at most)


class _Drain(threading.Thread):
    """Read a pipe to its end, keeping at most ``cap`` bytes and counting the rest.

    It owns the descriptor and polls it, so :meth:`finish` can stop it even while a process
    the student left behind still holds the other end open.  Where pipes cannot be polled
    (Windows), it reads until the end, and :meth:`finish` stops waiting for it instead.
    """

    def __init__(self, fd: int, cap: int) -> None:
        super().__init__(daemon=True)
        self.fd, self.cap = fd, cap
        self._pollable = this_platform().pollable_pipes
        self.kept = bytearray()
        self.dropped = 0
        self._halt = threading.Event()
        self.start()

    def run(self) -> None:
        try:
            while not self._halt.is_set():
                if self._pollable and not select.select([self.fd], [], [], 0.1)[0]:
                    continue
                chunk = os.read(self.fd, 1 << 16)
                if not chunk:
                    break
                room = self.cap - len(self.kept)
                if room > 0:
                    self.kept += chunk[:room]
                self.dropped += max(0, len(chunk) - max(room, 0))
        finally:
            os.close(self.fd)

    def finish(self, grace: float) -> None:
        """Wait up to ``grace`` seconds for the end of the pipe, then stop reading."""
        self.join(grace)
        self._halt.set()
        self.join(None if self._pollable else KILL_GRACE_S)


def run_script(submission: Submission, rel: str, limits: Limits,
               launched: threading.Event | None = None,
               fork_server: ForkServerAddress | None = None, *, read: bool = False,
               questions: Headings | None = None) -> FileRun:
    """Run one script of ``submission`` (or a Markdown write-up's Python blocks) in the
    sandbox and report what it left behind; with ``read``, read a PDF write-up's text there
    instead.

    ``launched`` is set as soon as the child process exists (or failed to start).  With a
    ``fork_server`` the child is forked from it instead of started as a new interpreter.
    """
    started = time.perf_counter()
    questions = questions or {}
    with scratch_folder("graspgrade-run-") as scratch:
        work, tmp = Path(scratch) / "work", Path(scratch) / "tmp"
        tmp.mkdir()
        shutil.copytree(submission.root, work, symlinks=True)
        out_read, out_write = os.pipe()
        config = {"file": rel, "time_limit": limits.time_s, "read": read,
                  "preload": [] if read else list(preloads(limits.packages)),
                  "wall_limit": wall_backstop(limits.time_s),
                  **sandbox_config(limits, limits.time_s)}
        env = sandbox_environment(work, tmp)
        values_file = Path(scratch) / "values.json"
        try:
            if config["portable"]:
                proc = _start_portable(config, work, env, out_write, values_file)
                results_fd = None
            else:
                proc, results_fd = _start_confined(config, work, env, out_write,
                                                   None if read else fork_server)
        finally:
            os.close(out_write)
            if launched is not None:
                launched.set()
        output = _Drain(out_read, limits.output_kb * 1024)
        results = None if results_fd is None else _Drain(results_fd, RESULTS_CAP)
        killed = True
        counted = FORKED_CPU.watch(proc.pid) if isinstance(proc, ForkedChild) else None
        try:
            killed = _waited(proc, limits, watch=not config["portable"])
        finally:
            if counted:
                counted(proc.cpu_s)
            end_run(proc.pid)
            proc.wait()
        if results is not None:
            results.finish(grace=2)
        output.finish(grace=0.5)
        payload = _read_values(values_file) if results is None else bytes(results.kept)
    if getattr(proc, "server_lost", False):
        # The fork server died under this run (another script may have killed it): run the
        # file again in a fresh interpreter, so that only the culprit is left to fail.
        return run_script(submission, rel, limits, read=read, questions=questions)
    script = Path(rel).suffix.lower() == ".py" and questions
    source = _source(submission, rel) if script else None  # (read once, for both)
    lines = script_sections(source, questions) if script else ()
    outcome = _interpret(rel, proc.returncode, killed, payload, limits, lines)
    errors = outcome.errors
    if output.dropped:
        errors.append(RunError(rel, "output-limit",
                               f"printed more than {limits.output_kb} KB; the first "
                               f"{limits.output_kb} KB are kept and {output.dropped:,} bytes "
                               "more were dropped"))
    return FileRun(rel, tuple(outcome.values), tuple(errors),
                   bytes(output.kept).decode("utf-8", "replace"), output.dropped,
                   time.perf_counter() - started, refused=tuple(outcome.refused),
                   figures=tuple(outcome.figures), figures_dropped=outcome.figures_dropped,
                   texts=_texts(submission, rel, outcome.pages, questions, source),
                   document=_document(submission, rel) if read else None,
                   headings=frozenset(filter(None, lines)))


def _waited(proc: subprocess.Popen | ForkedChild, limits: Limits, watch: bool) -> bool:
    """Wait for the run's child to end; True if it had to be stopped: it outlived the clock's
    backstop, or (``watch``: the confined path, where /proc shows the run's processes, and a
    child that can be waited for in slices) its processes used the run's CPU time and its
    grace without ending, which is a run that ignores the alarm.  Stopped while its
    processes are still a tree, so that the kill finds every one of them."""
    stop = time.monotonic() + wall_backstop(limits.time_s) + KILL_GRACE_S
    watch = watch and getattr(proc, "pollable", True)
    while True:
        try:
            proc.wait(timeout=0.25 if watch else max(stop - time.monotonic(), 0))
            return False
        except subprocess.TimeoutExpired:
            if time.monotonic() >= stop or (
                    watch and tree_cpu_s(proc.pid) >= limits.time_s + KILL_GRACE_S):
                return True


def _start_confined(config: dict, work: Path, env: dict[str, str], out_write: int,
                    fork_server: ForkServerAddress | None
                    ) -> tuple[subprocess.Popen | ForkedChild, int]:
    """The confined path's child, forked from ``fork_server`` or started afresh, with the
    read end of its results pipe."""
    read_end, write_end = os.pipe()
    try:
        if fork_server is not None:
            try:
                return ForkedChild(fork_server, {**config, "cwd": str(work), "env": env},
                                   out_write, write_end), read_end
            except (OSError, ValueError, KeyError):
                pass  # the server is gone (killed): start a fresh interpreter
        return subprocess.Popen(
            [sys.executable, "-I", "-S", str(HARNESS),
             json.dumps({**config, "results_fd": write_end})],
            cwd=work, env=env, stdin=subprocess.DEVNULL, stdout=out_write,
            stderr=out_write, pass_fds=(write_end,), start_new_session=True), read_end
    finally:
        os.close(write_end)


def _start_portable(config: dict, work: Path, env: dict[str, str], out_write: int,
                    values: Path) -> subprocess.Popen:
    """The portable path's child: a plain subprocess, in a process group of its own where
    the platform has them, writing its values to the file ``values``."""
    return subprocess.Popen(
        [sys.executable, "-I", "-S", str(HARNESS),
         json.dumps({**config, "results_file": str(values)})],
        cwd=work, env=env, stdin=subprocess.DEVNULL, stdout=out_write, stderr=out_write,
        **new_process_group())


def _read_values(path: Path) -> bytes:
    """What a portable run wrote to its values file (empty when it wrote none)."""
    try:
        with open(path, "rb") as values:
            return values.read(RESULTS_CAP)
    except OSError:
        return b""


def _death(rel: str, number: int, limits: Limits) -> RunError:
    """The error for a process that a signal ended before it could report."""
    if number == getattr(signal, "SIGXCPU", None):  # the CPU-time backstop: the alarm failed
        return RunError(rel, "timeout", _unanswered_alarm(limits))
    if number == signal.SIGSEGV:
        return RunError(rel, "memory", "the process crashed with a segmentation fault, most "
                                       "often from recursion too deep for the stack (after "
                                       "sys.setrecursionlimit)")
    name = signal.Signals(number).name if number in signal.valid_signals() else str(number)
    if number == signal.SIGKILL:
        return RunError(rel, "memory", f"the process was killed ({name}), probably for "
                                       "using too much memory")
    return RunError(rel, "exception", f"the process died with signal {name}")


def _unanswered_alarm(limits: Limits) -> str:
    return (f"stopped after {limits.time_s:g} s without finishing, and did not respond to the "
            "alarm")


@dataclass(frozen=True)
class _Outcome:
    """What a script's run meant: its errors, values, refused values and figures."""

    errors: list[RunError]
    values: list[Value] = ()
    refused: list[Refusal] = ()
    figures: list[Figure] = ()
    figures_dropped: int = 0
    pages: list[str] = ()  # a PDF write-up's text, page by page


def _interpret(rel: str, returncode: int, killed: bool, payload: bytes, limits: Limits,
               lines: Sequence[str | None] = ()) -> _Outcome:
    """What a run's exit and payload mean: its errors, its values, the values refused (by
    the sandbox, or by the grader's own decoder), and its figures.  ``killed``: it was
    stopped from here, having ignored the alarm; ``lines``: the question section of each of
    a script's lines, its values' and figures' sections."""
    if killed:
        return _Outcome([RunError(rel, "timeout", _unanswered_alarm(limits))])
    ran = payload.startswith(STARTED)  # (its code ran: it was read, and it parsed)
    payload = payload[len(STARTED):] if ran else payload
    try:  # (the channel is the student's too: anything may be in it, nested however deep)
        document = json.loads(payload)
        trees, error = document.get("values", []), document["error"]
    except (ValueError, KeyError, TypeError, AttributeError, RecursionError):
        if returncode and returncode < 0:
            return _Outcome([_death(rel, -returncode, limits)])
        if payload:
            return _Outcome([RunError(rel, "exception", "its values could not be read: "
                                      "something in the script wrote into the grader's "
                                      "channel")])
        return _Outcome([RunError(rel, "exception", "the script ended the process before its "
                                  f"values could be read (exit status {returncode}), for "
                                  "example with os._exit()")])
    errors = []
    if isinstance(error, dict) and error.get("kind") in ("syntax", "exception", "timeout",
                                                          "memory", "forbidden", "output-limit",
                                                          "unreadable"):
        line = error.get("line")
        kind = "exception" if ran and error["kind"] in ("syntax", "unreadable") else \
            error["kind"]
        errors.append(RunError(rel, kind, str(error.get("message", ""))[:20_000],
                               line if isinstance(line, int) else None))
    decoder = Decoder(rel)
    values, refused = decoder.decode(trees, lines=lines)
    sent = document.get("figures")
    drawn = figures(rel, sent, lines=lines, shown=document.get("figure_lines"))
    claimed = document.get("figures_dropped")
    dropped = claimed if isinstance(claimed, int) and 0 <= claimed < 10**6 else 0
    dropped += max(0, len(sent) - len(drawn)) if isinstance(sent, list) else 0
    pages = document.get("text")
    pages = [p for p in pages if isinstance(p, str)][:100] if isinstance(pages, list) else []
    return _Outcome(errors + decoder.errors(), values,
                    refused + refusals(rel, document.get("refused")), drawn, dropped,
                    [p[:MAX_TEXT] for p in pages])


def _source(submission: Submission, rel: str) -> str:
    """A file's text (a script's as Python reads it), as far as ``MAX_PROSE`` bytes reach."""
    with open(submission.root / rel, "rb") as file:
        data = file.read(MAX_PROSE)
    return python_text(data) if rel.lower().endswith(".py") else data.decode("utf-8",
                                                                               "replace")


def _document(submission: Submission, rel: str) -> bytes | None:
    """A PDF write-up's bytes, if it is small enough to keep."""
    path = submission.root / rel
    if path.is_symlink() or path.stat().st_size > MAX_DOCUMENT_BYTES:
        return None
    return path.read_bytes()


def _texts(submission: Submission, rel: str, pages: list[str], questions: Headings,
           source: str | None = None) -> tuple[Text, ...]:
    """The passages of a file that name questions: a script's labelled comments, a
    write-up's sections (a PDF's from its pages' text); ``source``: the file's text, if it
    was read already."""
    suffix = Path(rel).suffix.lower()
    if not questions:
        return ()
    if suffix == ".pdf":
        found, where = sections("\n".join(pages), questions), "pdf"
    elif suffix in (".md", ".markdown"):
        found, where = sections(_source(submission, rel), questions), "write-up"
    else:
        found, where = comments(source or _source(submission, rel), questions), "comment"
    return tuple(Text(rel, qid, text[:MAX_TEXT], None, where) for qid, text in found.items())


def _run_file(submission: Submission, rel: str, limits: Limits, questions: Headings,
              launched: threading.Event, fork_server: ForkServerAddress | None,
              kernel_server: ForkServerAddress | None, room: FigureRoom) -> FileRun:
    return room.fit(_run_one(submission, rel, limits, questions, launched, fork_server,
                             kernel_server))


def _run_one(submission: Submission, rel: str, limits: Limits, questions: Headings,
             launched: threading.Event, fork_server: ForkServerAddress | None,
             kernel_server: ForkServerAddress | None) -> FileRun:
    suffix = Path(rel).suffix.lower()
    if suffix == ".ipynb":
        from autograder.sandbox.notebooks import run_notebook  # nbclient loads only for notebooks

        return run_notebook(submission, rel, limits, questions, launched, kernel_server)
    if suffix in (".md", ".markdown") and not any(
            line.lstrip().startswith(("```", "~~~"))
            for line in _source(submission, rel).splitlines()):
        launched.set()  # a write-up without code: read, not run
        return FileRun(rel, (), (), "", 0, 0.0, texts=_texts(submission, rel, [], questions))
    return run_script(submission, rel, limits, launched, fork_server, read=suffix == ".pdf",
                      questions=questions)


def start_runs(submission: Submission, limits: Limits, pool: ThreadPoolExecutor, jobs: int,
               questions: Headings, fork_server: ForkServerAddress | None = None,
               kernel_server: ForkServerAddress | None = None) -> list[Future[FileRun]]:
    """Start every file of ``submission``; the futures finish as the children do.  With
    fork servers (ForkServers), scripts are forked from ``fork_server`` and notebooks' kernels
    from ``kernel_server``.

    Returns once the first ``jobs`` children are running, so that whatever the caller does
    next (importing sympy, loading the cache) does not compete with their start.
    ``questions`` are the ids a notebook's headings may name.
    """
    files = [*submission.files, *submission.writeups]
    events = [threading.Event() for _ in files]
    room = FigureRoom()  # (what the runs' figures may hold of the grader's memory, in all)
    futures = [pool.submit(_run_file, submission, rel, limits, questions, event, fork_server,
                           kernel_server, room) for rel, event in zip(files, events)]
    for event in events[:jobs]:
        event.wait(timeout=10)
    return futures


def capture(submission: Submission, futures: list[Future[FileRun]]) -> Capture:
    return Capture(submission.name, tuple(f.result() for f in futures),
                   tuple(submission.problems), tuple(submission.notices))
