"""Inside the sandbox: the fork servers, of scripts (``harness.py --serve``) and of
notebook kernels (``kernel.py --serve``).

Prepared once (the import path, the blocker, the codec and sympy imported; a kernel's server
imports IPython's kernel too), it forks one sandboxed run per request; each forked child
closes what it inherited of the server, limits and confines itself and then becomes what its
server was started for: a script's run (the harness's :func:`run_file`) or a kernel.  The
harness module is handed in by the file that loaded this one by path.
"""

import json
import os
import signal


def _start_forked(request, fds, codec, confinement, harness, begin):
    """In a child forked by :func:`serve`: become an ordinary sandboxed run of one file.

    Before anything else it closes every descriptor but its own two: the server's listening
    socket, and its connections to the other runs in flight, whose exit statuses they carry.
    """
    out_fd, results_fd = fds
    keep = sorted({0, 1, 2, out_fd, results_fd})
    for low, high in zip([-1, *keep], [*keep, os.sysconf("SC_OPEN_MAX")]):
        if low + 1 < high:  # (closerange(n, n) would close everything from n on)
            os.closerange(low + 1, high)
    os.setsid()
    harness._die_with_parent()
    harness._adopt_orphans()
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.dup2(out_fd, 1)
    os.dup2(out_fd, 2)
    os.close(out_fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    import tempfile

    tempfile.tempdir = None  # TMPDIR is the run's own now
    harness._limit(request)
    results_fd = harness.hide_descriptor(results_fd)
    harness.confine(request, confinement, results_fd)
    harness._student_path()
    begin(request, results_fd, codec)


def _report_exit(connection, pid, in_flight):
    """Wait for the forked child ``pid``; send its wait status and the CPU time it and the
    children it waited for used (a run's init, when the run ended by itself)."""
    _, status, usage = os.wait4(pid, 0)
    try:
        connection.sendall(json.dumps({"status": status, "cpu": usage.ru_utime
                                       + usage.ru_stime}).encode() + b"\n")
    except OSError:
        pass
    finally:
        in_flight.discard(connection)
        connection.close()


def _answered(connection, pid, in_flight):
    """Tell the client the forked child's pid, and wait for the child in a thread that
    reports how it ended; False when the client has left or no thread can start."""
    import threading

    try:
        connection.sendall(json.dumps({"pid": pid}).encode() + b"\n")
        threading.Thread(target=_report_exit, args=(connection, pid, in_flight),
                         daemon=True).start()
    except (OSError, RuntimeError):
        return False
    return True


def _receive(connection, buffer, token_hash):
    """A request: ``token (32 bytes) + JSON``, with two descriptors attached.

    The message is read into ``buffer``, which is reused and zeroed once read, so no copy of
    a token (nor of another run's request) is left in the memory every forked child inherits.
    Returns the request and its descriptors (None when the token is wrong)."""
    import hashlib
    import hmac
    import socket

    fds, size = [], 0
    try:
        size, ancillary, _, _ = connection.recvmsg_into(
            [buffer], socket.CMSG_SPACE(2 * 4))
        for level, kind, data in ancillary:
            if level == socket.SOL_SOCKET and kind == socket.SCM_RIGHTS:
                fds += list(memoryview(data).cast("i")[:len(data) // 4])
        valid = len(fds) == 2 and size > 32 and hmac.compare_digest(
            hashlib.sha256(memoryview(buffer)[:32]).digest(), token_hash)
        request = json.loads(bytes(buffer[32:size])) if valid else None
    except (OSError, ValueError):
        request = None
    finally:  # (all of it: no child inherits what another run's request said either)
        buffer[:max(size, 32)] = bytes(max(size, 32))
    if request is None:
        for fd in fds:
            os.close(fd)
    return request, fds


def serve(config, harness, begin, preload=()):
    """A fork server: prepared once (sympy and the modules ``preload`` imported), it forks
    one child per request, which ends as ``begin(request, results_fd, codec)``.

    Requests come over the UNIX socket ``config["socket"]`` with the child's stdout and
    results pipes attached, and must carry the token whose SHA-256 is ``config["token"]``
    (the server keeps only the hash, and no copy of a token it received, so a forked child
    cannot forge requests).  It answers with the child's pid, then with its exit status and
    CPU time.
    """
    import socket

    token_hash = bytes.fromhex(config["token"])
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(config["socket"])
    listener.listen(64)
    harness._die_with_parent()
    codec, confinement = harness._prepare(config), harness._confinement_module(config)
    harness.preload(preload, config.get("preload", ()))  # the point of a fork server

    buffer = bytearray(1 << 16)
    in_flight = {listener}  # every socket a forked child must not keep
    while True:
        connection, _ = listener.accept()
        request, fds = _receive(connection, buffer, token_hash)
        if request is None:
            connection.close()
            continue
        in_flight.add(connection)
        try:
            pid = os.fork()
        except OSError:  # (no process left to fork: this request fails, the server stays)
            pid = None
        if pid == 0:
            for held in list(in_flight):  # closed below, by number: never again by object
                held.detach()
            try:
                _start_forked(request, fds, codec, confinement, harness, begin)
            finally:
                os._exit(70)
        for fd in fds:
            os.close(fd)
        if pid is None or not _answered(connection, pid, in_flight):
            in_flight.discard(connection)
            connection.close()
            if pid is not None:  # a run nobody waits for: ended now (the relay ends its tree)
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
