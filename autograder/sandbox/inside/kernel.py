"""The sandbox side of a notebook run: an ordinary ipykernel, inside the script sandbox.

Started by the kernel manager of :mod:`autograder.sandbox.notebooks` as
``python -I -S kernel.py CONFIG -f CONNECTION_FILE``.  It enters the same sandbox as a
script (``harness.py``, loaded by path: limits, confinement, import path without the grader, no
keyboard), then starts IPython's kernel, bounds each cell's CPU time, and registers a
``post_run_cell`` hook.  After every cell
the hook encodes the values the cell bound or rebound and appends them, keyed by the cell's
execution count, as one JSON line to the results file; the grader maps execution counts to
cells and cells to question sections.  The kernel talks to the grader over UNIX sockets
(ZMQ's ipc transport) in its temporary folder, so it needs no network; on the portable path
(:mod:`autograder.sandbox.platform`) it enters the portable sandbox instead, and talks over
loopback TCP,
as Jupyter does by default.
"""

import importlib.util
import json
import os
import signal
import sys
from pathlib import Path

IPYTHON_NAMES = frozenset({"In", "Out", "exit", "quit", "get_ipython"})


def _load_harness():
    spec = importlib.util.spec_from_file_location("_graspgrade_harness",
                                                  Path(__file__).with_name("harness.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class CappedOutput:
    """Keeps what the cells print to at most ``cap`` characters in all, counting the rest, so
    that no huge message leaves the kernel (the grader refuses them anyway)."""

    def __init__(self, cap):
        self.room, self.dropped = cap, 0

    def wrap(self, stream):
        write = stream.write

        def capped(text):
            kept = text[:max(self.room, 0)]
            self.room -= len(kept)
            self.dropped += len(text) - len(kept)
            if kept:
                write(kept)
            return len(text)

        stream.write = capped


class CellRecorder:
    """After each cell, write down what changed in the user namespace, and how much output
    was dropped so far."""

    def __init__(self, shell, child, codec, results_fd, output):
        self.shell, self.child, self.codec, self.fd = shell, child, codec, results_fd
        self.output = output
        self.seen = {}

    def __call__(self, result):
        namespace = self.shell.user_ns
        changed = [name for name, value in list(namespace.items())
                   if not name.startswith("_") and name not in IPYTHON_NAMES
                   and self.seen.get(name) is not value]
        self.seen = {name: value for name, value in namespace.items()}
        try:
            values, refused = self.child.encode_values(namespace, self.codec, changed)
        except BaseException:  # a broken value must not break the kernel's loop
            values, refused = [], []
        line = self.child.dumps({"count": result.execution_count, "values": values,
                                 "refused": refused, "dropped": self.output.dropped}) + "\n"
        self.child.write_all(self.fd, line.encode())


class CellClock:
    """Stops a cell that has used ``seconds`` of CPU time with a KeyboardInterrupt, as the
    grader's interrupt would: armed before each cell runs, disarmed after.  CPU time, not the
    clock, so a cell's verdict is the same on a busy machine; the grader's own wall-clock
    timeout stays as the backstop for a cell that waits."""

    def __init__(self, seconds):
        self.seconds = seconds
        if hasattr(signal, "setitimer"):
            signal.signal(signal.SIGPROF, self._expire)

    @staticmethod
    def _expire(*_):
        raise KeyboardInterrupt("the cell used up its computing time")

    def start(self, *_):
        if hasattr(signal, "setitimer"):
            signal.setitimer(signal.ITIMER_PROF, self.seconds)

    def stop(self, *_):
        if hasattr(signal, "setitimer"):
            signal.setitimer(signal.ITIMER_PROF, 0)


def tolerate_missing_matplotlib(shell):
    """``%matplotlib inline`` in a setup cell must not fail that whole cell (and with it the
    imports after it) where matplotlib is not installed: it becomes a note instead."""
    original = shell.find_line_magic("matplotlib")

    def matplotlib(line=""):
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            print("(matplotlib is not installed where this notebook is graded: plots are skipped)")
            return None
        return original(line)

    shell.register_magic_function(matplotlib, "line", "matplotlib")


KERNEL_PACKAGES = ("IPython", "ipykernel", "matplotlib_inline")
"""What a cell may import besides what a script may: IPython's own display tools."""
PRELOAD = ("ipykernel.kernelapp", "ipykernel.ipkernel", "ipykernel.zmqshell", "ipykernel.debugger",
           "IPython.core.completerlib", "IPython.extensions.storemagic", "sqlite3")
"""What a kernel imports before the student's folder joins its import path: a kernels' fork
server once for every kernel it forks, a fresh kernel as it starts."""


def start_kernel(config, child, codec, results_fd, argv):
    """Become the kernel of one notebook, inside the sandbox already entered: ``argv`` are
    its arguments (``-f CONNECTION_FILE``); never returns."""
    from ipykernel.kernelapp import IPKernelApp

    sys.argv = [sys.argv[0], *argv]
    app = IPKernelApp.instance()
    app.initialize(argv)
    tolerate_missing_matplotlib(app.shell)
    output = CappedOutput(config["output_bytes"])
    for stream in (sys.stdout, sys.stderr):
        output.wrap(stream)
    recorder = CellRecorder(app.shell, child, codec, results_fd, output)
    recorder.seen = dict(app.shell.user_ns)  # what IPython put there is not the student's
    clock = CellClock(config["cell_seconds"])
    app.shell.events.register("pre_run_cell", clock.start)
    app.shell.events.register("post_run_cell", clock.stop)
    app.shell.events.register("post_run_cell", recorder)
    app.start()
    os._exit(0)  # (a forked kernel must not return into its server's loop)


def main():
    config = json.loads(sys.argv.pop(1))
    child = _load_harness()
    results_fd = child.hide_descriptor(
        os.open(config["results"], os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600))
    config["packages"] = [*config["packages"], *KERNEL_PACKAGES]
    if config["portable"]:
        codec = child.enter_portable(config, PRELOAD)
    else:  # (preloaded as a forked kernel has them: never from the student's folder)
        codec = child.enter_sandbox(config, PRELOAD, results_fd)
    start_kernel(config, child, codec, results_fd, sys.argv[1:])


def serve(config):
    """A fork server of kernels (see ``forkserver.py``): each request carries a kernel's
    settings, with its arguments as ``argv``, and its results file attached."""
    child = _load_harness()
    config["packages"] = [*config["packages"], *KERNEL_PACKAGES]
    child._load("forkserver", Path(__file__).with_name("forkserver.py")).serve(
        config, child, lambda request, results_fd, codec: start_kernel(
            request, child, codec, results_fd, request["argv"]), PRELOAD)


if __name__ == "__main__":
    if sys.argv[1] == "--serve":
        serve(json.loads(sys.argv[2]))
    else:
        main()
