"""The fork servers, from the grader's side: a sandboxed server that has Python, sympy and
the assignment's packages (for notebooks' kernels, IPython's kernel instead of the packages)
imported once, and forks every run of a process
that grades one hand-in after another (a batch's workers, ``demo``, a handout's self-test)
from there (``inside/forkserver.py``) instead of starting a fresh interpreter.

A server is reached over a socket in a private folder, with a token it knows only the hash
of; what it forks is a :class:`ForkedChild` here, watched through a pidfd of the grader's own.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from autograder.sandbox.ending import KILL_GRACE_S, end_run
from autograder.sandbox.launch import (BLOCKED, CODEC, HARNESS, KERNEL, confinement, preloads,
                                       sandbox_environment, sandbox_path)
from autograder.sandbox.platform import this_platform
from autograder.storage import remove_tree


@dataclass(frozen=True)
class ForkServerAddress:
    """How a grader process reaches a fork server: its socket and its token."""

    socket: str
    token: str


class ForkServer:
    """A sandboxed fork server: sympy and ``packages`` (:func:`preloads`) are imported once,
    and every script's process is forked from it (``harness.py --serve``) instead of
    starting afresh; with ``kernels``, every notebook's kernel instead (``kernel.py
    --serve``, sympy and IPython's kernel imported: a kernel's backend of plots is set per
    notebook, after the fork, so the packages are left for its cells to import).

    Its socket lives in a private folder, and requests must carry a token the server only
    knows the hash of, so the student processes it forks cannot ask it for anything.
    ``packages`` are what its runs' code may import (the assignment's limits say);
    ``preload`` what a scripts' server imports before its first run (default: what a fresh
    run imports, :func:`preloads`; ``()`` for sympy alone, as benchmarks/bench_preload.py
    compares).
    """

    def __init__(self, packages: tuple[str, ...] = (), *, kernels: bool = False,
                 preload: tuple[str, ...] | None = None) -> None:
        self.address: ForkServerAddress | None = None
        self.packages = packages
        self.program = KERNEL if kernels else HARNESS
        self.preload = () if kernels else preloads(packages) if preload is None else preload
        if not this_platform().portable:  # the portable path forks nothing
            self._start()

    def _start(self) -> None:
        self._folder = tempfile.mkdtemp(prefix="graspgrade-forks-")
        os.chmod(self._folder, 0o700)
        token = secrets.token_hex(32)
        self.address = ForkServerAddress(str(Path(self._folder) / "socket"), token)
        config = {"socket": self.address.socket, "path": sandbox_path(), "codec": str(CODEC),
                  "blocked": list(BLOCKED), "packages": list(self.packages),
                  "preload": list(self.preload),
                  "confine": confinement(),
                  "token": hashlib.sha256(bytes.fromhex(token)).hexdigest()}
        folder = Path(self._folder)
        self._process = subprocess.Popen(
            [sys.executable, "-I", "-S", str(self.program), "--serve", json.dumps(config)],
            cwd=folder, env=sandbox_environment(folder, folder), stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + 60
        while not Path(self.address.socket).exists():
            if self._process.poll() is not None or time.monotonic() > deadline:
                self.close()
                raise RuntimeError("the sandbox fork server did not start")
            time.sleep(0.01)

    def live_address(self) -> ForkServerAddress | None:
        """The address of a running server: a killed one is replaced first (None on the
        portable path, which has none)."""
        if self.address is None:
            return None
        if self._process.poll() is not None:
            self.close()
            self._start()
        return self.address

    def close(self) -> None:
        if self.address is None:
            return
        end_run(self._process.pid)  # the server, and every run it forked still going
        self._process.wait()
        remove_tree(self._folder)

    def __enter__(self) -> "ForkServer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def may_hold_notebooks(paths: Iterable[Path]) -> bool:
    """Whether the hand-ins at ``paths`` (files, folders) have a notebook, or a zip that may
    hold one."""
    return any(path.suffix.lower() in (".ipynb", ".zip") for root in paths
               for path in ([root] if root.is_file() else root.rglob("*")))


class ForkServers:
    """The fork servers of a process that grades one hand-in after another (a batch, the
    demo, a handout's self-test): one for scripts, and one for notebooks' kernels when
    ``notebooks`` (its start costs about as much as one fresh kernel's).  Both end with it."""

    def __init__(self, packages: tuple[str, ...], *, notebooks: bool) -> None:
        self.scripts = ForkServer(packages)
        try:
            self.kernels = ForkServer(packages, kernels=True) if notebooks else None
        except BaseException:
            self.scripts.close()
            raise

    def addresses(self) -> tuple[ForkServerAddress | None, ForkServerAddress | None]:
        """The live addresses of the scripts' server and the kernels' (a killed one is
        replaced first), as ``grade`` takes them."""
        return (self.scripts.live_address(),
                self.kernels.live_address() if self.kernels else None)

    def close(self) -> None:
        try:
            self.scripts.close()
        finally:
            if self.kernels:
                self.kernels.close()

    def __enter__(self) -> "ForkServers":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ForkedChild:
    """A process forked by a fork server, with the part of Popen's interface that runs and
    the kernel manager of a notebook use.

    When the process has ended is seen from here, through a pidfd, not taken from the
    server's word; only how it ended (the wait status) is the server's, read as one line
    once the process is gone.  Nothing a forked run can reach carries that line: the
    connection is closed in every forked child (``inside/forkserver.py``).
    """

    def __init__(self, address: ForkServerAddress, request: dict, out_fd: int,
                 results_fd: int) -> None:
        self._connection = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self._connection.connect(address.socket)
        message = bytes.fromhex(address.token) + json.dumps(request).encode()
        socket.send_fds(self._connection, [message], [out_fd, results_fd])
        self._reader = self._connection.makefile("rb")
        self.pid = int(json.loads(self._reader.readline())["pid"])
        try:
            self._ended: int | None = os.pidfd_open(self.pid)
        except OSError:  # gone already (or a kernel without pidfds): the server's word only
            self._ended = None
        self.returncode: int | None = None
        self.server_lost = False  # the server died before it could report the exit status
        self.cpu_s = 0.0  # the CPU time it used, as the server reports it once it has ended
        self.stdin = self.stdout = self.stderr = None  # (Popen's pipes: none here)

    @property
    def pollable(self) -> bool:
        """Whether :meth:`wait` may be called again after a timeout: with a pidfd; without
        one, the server's report is read from a socket, which a timed-out read leaves
        unusable."""
        return self._ended is not None

    def wait(self, timeout: float | None = None) -> int:
        if self.returncode is None:
            if self._ended is not None:
                ended = select.poll()
                ended.register(self._ended, select.POLLIN)
                if not ended.poll(None if timeout is None else timeout * 1000):
                    raise subprocess.TimeoutExpired("forked child", timeout)
            self._connection.settimeout(timeout if self._ended is None else KILL_GRACE_S)
            try:
                ended = json.loads(self._reader.readline())
                status, self.cpu_s = int(ended["status"]), float(ended["cpu"])
            except (TimeoutError, socket.timeout):
                if self._ended is None:
                    raise subprocess.TimeoutExpired("forked child", timeout) from None
                status, self.server_lost = 0, True
            except (OSError, ValueError, KeyError, TypeError):
                status, self.server_lost = 0, True
            self.returncode = os.waitstatus_to_exitcode(status) if status else 0
            self._connection.close()
            if self._ended is not None:
                os.close(self._ended)
                self._ended = None
        return self.returncode

    def poll(self) -> int | None:
        try:
            return self.wait(0) if self.pollable or self.returncode is not None else None
        except subprocess.TimeoutExpired:
            return None

    def send_signal(self, signum: int) -> None:
        """Signal the process through its pidfd (never a process that took over its pid);
        nothing once it has ended."""
        if self.returncode is None and self._ended is not None:
            try:
                signal.pidfd_send_signal(self._ended, signum)
            except ProcessLookupError:
                pass

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)

    def terminate(self) -> None:
        self.send_signal(signal.SIGTERM)
