"""The run stage for notebooks: nbclient executes them on a sandboxed ipykernel.

The kernel is an ordinary ipykernel started through a private kernelspec whose command is
``inside/kernel.py`` (the script sandbox around IPython), in a temporary copy of the
submission with the scrubbed environment of scripts.  Each cell has the per-file time limit,
in CPU time (interrupted when it is used up, then the next cell runs); the whole notebook has
its own limit, a CPU-time limit on the kernel, after which it ends.  Wall-clock timeouts
(:func:`autograder.budget.wall_backstop` of each) are the backstops for cells that wait.  Cells that raise do not stop the run.
Output is kept up to the same cap as for scripts: the kernel drops what is printed past it
(and says how much), and the grader refuses any message larger than ``MAX_MESSAGE_BYTES``
and queues few, so that its own memory stays bounded whatever the kernel sends.

The kernel's sockets live in a tiny tmpfs folder of the sandbox's own (nothing it writes
there reaches the disk), which the grader reaches through the kernel's ``/proc/PID/root``.
On the portable path (``platform.py``) the kernel is in the portable sandbox instead,
and talks to the grader over loopback TCP, as Jupyter does by default.

Values are captured after every cell, so a name reused in several sections (``Kbtotal`` in
Q1 and in Q2) answers each section with the value it had there.  A cell's section is the
question named by the latest markdown heading before it (``## Q2``, ``Question 2``,
``Q2)``), or a ``Q2`` tag on the cell.
"""

from __future__ import annotations

import atexit
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from autograder.authoring.assignment import Limits
from autograder.budget import wall_backstop
from autograder.sandbox.ending import FORKED_CPU, KILL_GRACE_S, end_run, tree_cpu_s
from autograder.sandbox.launch import KERNEL, sandbox_config, sandbox_environment
from autograder.sandbox.forking import ForkedChild, ForkServerAddress
from autograder.sandbox.results import (MAX_FIGURES, MAX_FIGURES_BYTES, MAX_REFUSALS, MAX_TEXT,
                                        Decoder, Figure, FileRun, Refusal, RunError, Text,
                                        Value, figures, refusals)
from autograder.sandbox.sections import (MAX_PROSE, Headings, ends_section, labels,
                                         named_lines)
from autograder.sandbox.sections import sections as passages
from autograder.sandbox.submission import Submission
from autograder.storage import scratch_folder

KERNEL_NAME = "graspgrade-sandbox"
INLINE = "module://matplotlib_inline.backend_inline"
ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
"""A markdown line's text after a heading's #s or a bold mark: where a question is named."""
MAX_MESSAGE_BYTES = 4 << 20  # one frame of a kernel message (a plot is well under)
QUEUED_MESSAGES = 16  # per channel, before the kernel's side has to drop them
MAX_VALUES = 20_000  # values per notebook (each cell's payload: as for a script)
ERROR_KINDS = {"KeyboardInterrupt": "timeout", "MemoryError": "memory",
               "ForbiddenImport": "forbidden", "UndeclaredImport": "forbidden",
               "SyntaxError": "syntax",
               "IndentationError": "syntax", "TabError": "syntax"}


def cell_sections(cells: list[Any], questions: Headings) -> list[str | None]:
    """The question section of every cell (None before the first question is named): a
    cell tagged with a question's id, else the question the last markdown line that names
    one named (line by line: see :mod:`autograder.sandbox.sections`), or None after a
    heading of a question the assignment does not have."""
    found = labels(questions)
    sections, current, read = [], None, [0]
    for cell in cells:
        tags = {str(t).upper() for t in cell.get("metadata", {}).get("tags", [])}
        tagged = next((q for q, spellings in questions.items()
                       if any(s.upper() in tags for s in spellings)), None)
        for line, question, _ in named_lines(_prose(cell, read), found):
            current = question or (None if ends_section(line) else current)
        sections.append(tagged or current)
    return sections


def _prose(cell: Any, read: list[int]) -> str:
    """A markdown cell's text as far as the notebook's first :data:`MAX_PROSE` characters of
    markdown reach (``read``: how many the cells before it used); "" for other cells."""
    if cell.get("cell_type") != "markdown":
        return ""
    text = str(cell.get("source", ""))[:max(0, MAX_PROSE - read[0])]
    read[0] += len(text)
    return text


def _client_class():
    from nbclient import NotebookClient

    class CappedClient(NotebookClient):
        """nbclient's client, keeping at most ``output_cap`` bytes of cell output."""

        def __init__(self, nb: Any, output_cap: int, link: Path | None, **kw: Any) -> None:
            super().__init__(nb, **kw)
            self.output_cap, self.kept, self.dropped = output_cap, 0, 0
            self.link = link

        async def async_start_new_kernel_client(self):
            """Connect through the kernel's own view of its channel folder: ``link``, a
            short path to ``/proc/PID/root/CHANNEL`` (inside a mount namespace of the
            kernel's, that folder is a tmpfs the grader cannot see by its name); on the
            portable path (no ``link``), the kernel's TCP ports."""
            if self.link is None:
                return await super().async_start_new_kernel_client()
            channel = Path(self.km.connection_file).parent
            self.link.symlink_to(f"/proc/{self.km.provisioner.pid}/root{channel}")
            self.km.ip = str(self.link / Path(self.km.ip).name)
            return await super().async_start_new_kernel_client()

        def output(self, outs: list, msg: dict, display_id: str | None, cell_index: int):
            size = len(json.dumps(msg.get("content", {})))
            if self.kept + size > self.output_cap:
                if msg["msg_type"] != "error":
                    self.dropped += size
                    return None
                msg = {**msg, "content": _brief_error(msg.get("content", {}))}
                brief = len(json.dumps(msg["content"]))
                self.dropped += max(0, size - brief)
                size = brief
            self.kept += size
            return super().output(outs, msg, display_id, cell_index)

    return CappedClient


def _brief_error(content: dict) -> dict:
    """A cell's error past the output limit, cut short: which error, the start of its
    message and the last lines of its traceback (kept whole, each of 400 cells raising a
    1.5 MB message held 3.5 GB in the grader)."""
    trace = content.get("traceback")
    return {"ename": str(content.get("ename", ""))[:200],
            "evalue": str(content.get("evalue", ""))[:1000],
            "traceback": [str(line)[:1000] for line in trace[-5:]]
            if isinstance(trace, list) else []}


def _invalid(rel: str, reason: str, started: float) -> FileRun:
    return FileRun(rel, (), (RunError(rel, "invalid-notebook", reason),), "", 0,
                   time.perf_counter() - started)


def _student_traceback(out: dict) -> str:
    """IPython's traceback of an error output, keeping only the student's own cells."""
    entries = [ANSI.sub("", entry) for entry in out.get("traceback", [])]
    cells = [e.strip("\n") for e in entries if e.lstrip().startswith("Cell In[")]
    last = f"{out.get('ename', 'Error')}: {out.get('evalue', '')}".rstrip(": ")
    return "\n".join(["Traceback (most recent call last, your cells only):", *cells, last]
                     if cells else [last])


def _cell_errors(rel: str, nb: Any, sections: list[str | None], limits: Limits) -> list[RunError]:
    errors = []
    for index, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []) if cell.cell_type == "code" else []:
            if out.get("output_type") != "error":
                continue
            name = out.get("ename", "Error")
            kind = ERROR_KINDS.get(name, "exception")
            if kind == "timeout":
                text = (f"stopped after {limits.time_s:g} s without finishing: look for a loop "
                        "that never ends, or a very slow simplify(); the next cells still ran")
            elif name == "StdinNotImplementedError":
                text = ("input() is not available while grading: there is no keyboard. "
                        "Set the values in the notebook instead of asking for them.")
            else:
                text = _student_traceback(out)
            errors.append(RunError(rel, kind, f"cell {index + 1}: {text}"[:20_000],
                                   cell=index, section=sections[index]))
    return errors


def _values(rel: str, path: Path, nb: Any, sections: list[str | None], answered: bool
            ) -> tuple[list[Value], list[Refusal], list[RunError], int]:
    """The values the kernel recorded, those it (or the grader's decoder) refused, the
    decoder's errors, and how many bytes of output the kernel dropped.  A kernel that never
    ``answered`` may have said why (its files did not fit its confinement); one that did
    ran cells, which can write such a record too, and is not believed."""
    cell_of = {cell.get("execution_count"): i for i, cell in enumerate(nb.cells)
               if cell.cell_type == "code" and cell.get("execution_count")}
    values: list[Value] = []
    refused: list[Refusal] = []
    decoder, dropped = Decoder(rel, MAX_VALUES), 0
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return values, refused, [], 0
    unhoused = []  # the kernel ended before any cell: the hand-in did not fit its room
    for line in lines[:10_000]:
        try:
            record = json.loads(line)
            if "count" not in record:
                if not answered and record["error"]["kind"] == "unreadable":
                    unhoused = [RunError(rel, "unreadable",
                                         str(record["error"]["message"])[:2000])]
                continue
            index = cell_of.get(record["count"])
            trees = record["values"]
            dropped = max(dropped, int(record.get("dropped", 0)))
        except (ValueError, KeyError, TypeError, AttributeError, OverflowError,
                RecursionError):  # (a cell can write into the file too)
            continue  # a line the kernel did not write whole
        section = sections[index] if index is not None else None
        found, refusing = decoder.decode(trees, index, section)
        values += found
        refused += refusing + refusals(rel, record.get("refused"), index, section)
    return values, refused[:MAX_REFUSALS], unhoused + decoder.errors(), dropped


def _watch_cells(client: Any, kernel_pid: list[int], limits: Limits, watch: bool
                 ) -> tuple[list[int], Callable[[], None]]:
    """Hold each cell to its CPU time from here, as a script's run is held (``watch``: on the
    confined path, where /proc shows the kernel's processes): the kernel's own clock
    interrupts a cell at ``limits.time_s``, but the cell's code can catch that, or stop the
    clock; one whose processes use its time and the grace without finishing has its kernel
    ended.  Returns the list that gets that cell's index, and what ends the watch."""
    overran: list[int] = []
    done = threading.Event()
    if not watch:
        return overran, done.set
    running: list[tuple[int, float]] = []  # the cell sent last, and the kernel's CPU then

    def on_cell_execute(cell_index: int, **_: Any) -> None:
        if kernel_pid:
            running[:] = [(cell_index, tree_cpu_s(kernel_pid[0]))]

    def watch_cells() -> None:
        while not done.wait(0.25):
            sent = list(running)
            if sent and tree_cpu_s(kernel_pid[0]) - sent[0][1] >= limits.time_s + KILL_GRACE_S:
                overran.append(sent[0][0])
                end_run(kernel_pid[0])
                return

    client.on_cell_execute = on_cell_execute
    client.on_cell_executed = lambda **_: running.clear()
    threading.Thread(target=watch_cells, daemon=True).start()
    return overran, done.set


def _kernel_manager(channel: Path, kernels: Path, portable: bool):
    """A kernel manager for the sandboxed kernel, on a ZMQ context of its own whose sockets
    refuse messages over ``MAX_MESSAGE_BYTES`` (ZMQ drops the connection before reading one)
    and queue at most ``QUEUED_MESSAGES``; over UNIX sockets, or loopback TCP when
    ``portable``."""
    import zmq
    import zmq.asyncio
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager

    context = zmq.asyncio.Context()
    context.setsockopt(zmq.MAXMSGSIZE, MAX_MESSAGE_BYTES)
    context.setsockopt(zmq.RCVHWM, QUEUED_MESSAGES)
    km = AsyncKernelManager(kernel_name=KERNEL_NAME, transport="tcp" if portable else "ipc",
                            context=context, connection_file=str(channel / "kernel.json"),
                            kernel_spec_manager=KernelSpecManager(kernel_dirs=[str(kernels)]))
    km.client_factory = _ready_client_class()
    return km


def _ready_client_class():
    from queue import Empty

    from jupyter_client.asynchronous import AsyncKernelClient

    class ReadyClient(AsyncKernelClient):
        """jupyter_client's client, ready as soon as the kernel has answered.  Its own wait
        goes on after the answer until IOPub has been quiet for 0.2 s, to drop the status
        messages of its question; nbclient reads only the messages of the cells it sends
        (by their parent's id), so those are ignored anyway, and each notebook starts
        0.2 s sooner."""

        async def wait_for_ready(self, timeout: float | None = None) -> None:
            deadline = time.monotonic() + (float("inf") if timeout is None else timeout)
            while True:
                self.kernel_info()
                try:
                    reply = await self.shell_channel.get_msg(timeout=1)
                except Empty:
                    reply = None
                if reply is not None and reply["msg_type"] == "kernel_info_reply":
                    try:  # and IOPub is connected (a new subscription may miss a message)
                        await self.iopub_channel.get_msg(timeout=0.2)
                        return
                    except Empty:
                        pass  # asked again
                if not await self.is_alive():
                    raise RuntimeError("the kernel died before it answered")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the kernel did not answer within {timeout:g} s")

    return ReadyClient


def _fork_kernels_from(km, server: ForkServerAddress, config: dict, results: Path) -> None:
    """Have ``km`` fork its kernel from the kernels' fork ``server`` instead of starting a
    new interpreter: jupyter_client's own local provisioner, whose process is the forked
    child (signalled as its process group, which is its own, so that an interrupt reaches
    the kernel inside; through its pidfd where the group cannot be).  Where the server is
    gone, or the child cannot be watched (no pidfd), the kernel is started afresh."""
    from jupyter_client.provisioning.local_provisioner import LocalProvisioner

    class ForkedProvisioner(LocalProvisioner):
        async def launch_kernel(self, cmd: list[str], **kwargs: Any):
            request = {**config, "argv": cmd[cmd.index(str(KERNEL)) + 2:],
                       "cwd": str(kwargs["cwd"]), "env": kwargs["env"]}
            quiet = os.open(os.devnull, os.O_WRONLY)
            values = os.open(results, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600)
            try:
                child = ForkedChild(server, request, quiet, values)
            except (OSError, ValueError, KeyError):
                child = None  # the server is gone
            finally:
                os.close(quiet)
                os.close(values)
            if child is None or not child.pollable:
                if child is not None:
                    end_run(child.pid)
                return await super().launch_kernel(cmd, **kwargs)
            self.process, self.pid, self.pgid = child, child.pid, child.pid
            self.cwd = kwargs["cwd"]
            return self.connection_info

    km.kernel_id = str(uuid.uuid4())
    km.provisioner = ForkedProvisioner(kernel_id=km.kernel_id, kernel_spec=km.kernel_spec,
                                       parent=km)


def run_notebook(submission: Submission, rel: str, limits: Limits, questions: Headings,
                 launched: threading.Event | None = None,
                 kernel_server: ForkServerAddress | None = None) -> FileRun:
    """Execute one notebook of ``submission`` in the sandbox and report its values per cell;
    with a ``kernel_server`` (ForkServers), its kernel is forked from that server."""
    import nbformat
    from nbclient.exceptions import DeadKernelError

    started = time.perf_counter()
    try:
        nb = nbformat.read(submission.root / rel, as_version=4)
        nbformat.validate(nb)
    except (ValueError, KeyError, TypeError, AttributeError, OSError, RecursionError,
            nbformat.ValidationError) as exc:  # NotJSONError is a ValueError
        if launched:
            launched.set()
        reason = str(exc).strip().splitlines()[0][:300] if str(exc).strip() else type(exc).__name__
        if isinstance(exc, nbformat.ValidationError) or "convert" in reason:
            reason = f"it is JSON, but not in the notebook format ({reason})"
        return _invalid(rel, f"not a readable Jupyter notebook: {reason}", started)
    for cell in nb.cells:  # outputs come from this run only: one the kernel skips (empty,
        if cell.cell_type == "code":  # or tagged skip-execution) would keep its file's
            cell.outputs, cell.execution_count = [], None
    sections = cell_sections(nb.cells, questions)
    errors: list[RunError] = []
    with scratch_folder("graspgrade-nb-") as scratch:
        work, tmp, kernels, channel = (Path(scratch) / d
                                       for d in ("work", "tmp", "kernels", "channel"))
        tmp.mkdir()
        channel.mkdir()
        shutil.copytree(submission.root, work, symlinks=True)
        results = Path(scratch) / "values.jsonl"
        config = {"results": str(results), "output_bytes": limits.output_kb * 1024,
                  "cell_seconds": limits.time_s, **sandbox_config(limits, limits.notebook_s)}
        if not config["portable"]:
            config["confine"]["channel"] = [str(channel)]
        spec_dir = kernels / KERNEL_NAME
        spec_dir.mkdir(parents=True)
        (spec_dir / "kernel.json").write_text(json.dumps({
            "argv": [sys.executable, "-I", "-S", str(KERNEL), json.dumps(config),
                     "-f", "{connection_file}"],
            "display_name": "graspgrade sandbox", "language": "python"}), encoding="utf-8")
        env = sandbox_environment(work, tmp)
        env["IPYTHONDIR"] = str(tmp / "ipython")
        env["MPLBACKEND"] = INLINE  # a cell's plots become its outputs, as in Jupyter
        km = _kernel_manager(channel, kernels, config["portable"])
        if kernel_server is not None and not config["portable"]:
            _fork_kernels_from(km, kernel_server, config, results)
        client = _client_class()(nb, output_cap=limits.output_kb * 1024, km=km,
                                 link=None if config["portable"] else Path(scratch) / "k",
                                 timeout=int(wall_backstop(limits.time_s)),
                                 interrupt_on_timeout=True,
                                 allow_errors=True, startup_timeout=60,
                                 shutdown_kernel="immediate", record_timing=False)
        expired = threading.Event()
        kernel_pid: list[int] = []
        counted: list = []  # a forked kernel's CPU time is counted from here (FORKED_CPU)

        def on_start(**_: Any) -> None:
            kernel_pid.append(km.provisioner.pid)
            if isinstance(km.provisioner.process, ForkedChild):
                counted.append(FORKED_CPU.watch(km.provisioner.pid))

        client.on_notebook_start = on_start
        overran, end_watch = _watch_cells(client, kernel_pid, limits, not config["portable"])

        def stop_everything() -> None:
            expired.set()
            for pid in kernel_pid:
                end_run(pid)

        watchdog = threading.Timer(wall_backstop(limits.notebook_s), stop_everything)
        watchdog.start()
        if launched:
            launched.set()
        died, answered = False, True
        try:
            client.execute(cwd=str(work), env=env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        except DeadKernelError:
            died = True
        except Exception as exc:  # the kernel did not start, or nbclient gave up on it
            answered = False
            errors.append(RunError(rel, "exception", f"the notebook could not be run: {exc}"))
        finally:
            # (a kernel that died before it answered leaves nbclient's clean-up registered
            # for the interpreter's exit, where it would fail and print a traceback)
            atexit.unregister(client._cleanup_kernel)
            watchdog.cancel()
            end_watch()
            for stop in counted:
                stop()
            for pid in kernel_pid:  # whatever the kernel left running goes with it
                end_run(pid)
        values, refused, decoding, kernel_dropped = _values(rel, results, nb, sections, answered)
        if overran:  # the kernel was ended here, for this cell
            cell = overran[0]
            errors.append(RunError(rel, "timeout", f"cell {cell + 1}: stopped after "
                                   f"{limits.time_s:g} s without finishing, and did not "
                                   "respond to the interrupt; the cells after it did not run",
                                   cell=cell, section=sections[cell]))
        elif died:
            errors.append(RunError(rel, "timeout" if expired.is_set() else "memory",
                                   f"the notebook was stopped after {limits.notebook_s:g} s in all"
                                   if expired.is_set() else
                                   "the kernel died (most often: out of memory, or past the "
                                   f"notebook's {limits.notebook_s:g} s of computing in all); "
                                   "cells after that point did not run"))
        errors = _cell_errors(rel, nb, sections, limits) + errors
        km.context.destroy(linger=0)
    dropped = client.dropped + kernel_dropped
    errors += decoding
    if dropped:
        errors.append(RunError(rel, "output-limit",
                               f"cells printed more than {limits.output_kb} KB; the rest "
                               f"({dropped:,} bytes) was dropped"))
    output = "".join(out.get("text", "") for cell in nb.cells if cell.cell_type == "code"
                     for out in cell.get("outputs", []) if out.get("output_type") == "stream")
    drawn, undrawn = _figures(rel, nb, sections)
    return FileRun(rel, tuple(values), tuple(errors), output[: limits.output_kb * 1024],
                   dropped, time.perf_counter() - started,
                   executed=nbformat.writes(nb), refused=tuple(refused), figures=drawn,
                   figures_dropped=undrawn, texts=_markdown(rel, nb, sections, questions),
                   headings=frozenset(filter(None, sections)))


def _markdown(rel: str, nb: Any, sections: list[str | None], questions: Headings
              ) -> tuple[Text, ...]:
    """Each question's markdown (the student's written answers), as one passage, the
    headings that name questions left out: a cell's lines up to its first such heading
    belong to the section before it, and each heading starts its question's."""
    found = labels(questions)
    parts: dict[str, tuple[int, list[str]]] = {}
    before, read = None, [0]
    for index, (cell, section) in enumerate(zip(nb.cells, sections)):
        text = _prose(cell, read)
        if text:
            headed = any(question for _, question, _ in named_lines(text, found))
            for qid, passage in passages(text, questions,
                                         start=before if headed else section).items():
                parts.setdefault(qid, (index, []))[1].append(passage)
        before = section
    return tuple(Text(rel, q, "\n\n".join(texts)[:MAX_TEXT], index, "notebook")
                 for q, (index, texts) in parts.items())


def _figures(rel: str, nb: Any, sections: list[str | None]) -> tuple[tuple[Figure, ...], int]:
    """The plots among the cells' outputs (PNG images), at most ``MAX_FIGURES``, and how many
    more there were."""
    drawn: list[Figure] = []
    more, room = 0, MAX_FIGURES_BYTES
    for index, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []) if cell.cell_type == "code" else ():
            png = out.get("data", {}).get("image/png") if out.get("output_type") in (
                "display_data", "execute_result") else None
            if not isinstance(png, str):
                continue
            found = figures(rel, ["".join(png.split())], index, len(drawn) + 1, sections[index],
                            room)
            if found and len(drawn) < MAX_FIGURES:
                drawn += found
                room -= len(found[0].png)
            else:
                more += 1
    return tuple(drawn), more
