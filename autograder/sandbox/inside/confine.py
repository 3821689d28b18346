"""Confinement of a sandboxed process: its own user, no network, a private process tree, and
a view of the file system without the grader's files.

Loaded by path inside the sandbox (``harness.py``) after the limits are set and before any
student code runs; standard library only.  Each layer is applied where the operating system
allows it, and :func:`confine` says which ones were not, and why, for the grader to pass on.
As root (as on Gradescope) it applies all of them; a grader run by an ordinary user gets
all but the own user, through a user namespace, where the kernel allows those:

- **files** (a mount namespace): only the system's folders (``SYSTEM``: /usr, /etc, /dev...)
  stay in view; everything else at the top (/home, /root, /opt, /srv, /work, /autograder
  ...) and every ``hide`` path (the grader's packages, wherever they are installed, and its
  cache) become empty, unreadable mounts; the ``private`` folders (the temporary folder,
  ``/dev/shm``) become new, empty ones, so nothing written there outlives the run or is seen
  by another run; the run's ``own`` folders (its working and temporary folders) become small
  tmpfs copies of themselves, and its ``channel`` folders (a notebook kernel's sockets, which
  the grader reaches through ``/proc/PID/root``) tiny ones, so it cannot fill the disk; and
  the folders the process needs (its interpreter, its packages) are bound back, read-only,
  where a hidden or closed folder covered them.  A ``hide`` path that is neither a folder
  nor a file is skipped, and named among what did not apply.
- **network** (a network namespace): only a loopback that is down, so no connection leaves.
- **processes** (a PID namespace): the process becomes the init of a tree of its own, /proc
  shows only that tree, and when it ends, everything it started ends with it.
- **user** (root only): a uid of its own (``uid_base`` + the grader-side pid, so concurrent
  runs cannot touch each other), no groups, no new privileges through setuid programs, and a
  cap on its processes; the working folders are handed to it first.  Without root, the
  process keeps its uid and is moved into a second user namespace instead, which has no
  power over the mounts that hide the grader's files.
"""

import ctypes
import os
import resource
import shutil
import signal
import stat
from pathlib import Path

CLONE_NEWNS = 0x00020000
CLONE_NEWIPC = 0x08000000
CLONE_NEWUSER = 0x10000000
CLONE_NEWPID = 0x20000000
CLONE_NEWNET = 0x40000000
MS_RDONLY, MS_NOSUID, MS_NODEV, MS_NOEXEC, MS_REMOUNT = 0x1, 0x2, 0x4, 0x8, 0x20
MS_NOATIME, MS_NODIRATIME, MS_BIND, MS_REC = 0x400, 0x800, 0x1000, 0x4000
MS_PRIVATE, MS_RELATIME = 0x40000, 0x200000
PR_SET_PDEATHSIG, PR_SET_NO_NEW_PRIVS = 1, 38
MAX_PROCESSES = 256
FALLBACK_UID = 65534  # nobody, where the kernel knows no uids beyond the usual range
SYSTEM = frozenset({"bin", "dev", "etc", "lib", "lib32", "lib64", "libx32", "proc", "sbin",
                    "sys", "usr"})  # the top-level folders left in view
PRIVATE = "mode=1777,size=64m,nr_inodes=10000"  # tmpfs options of a new private folder
OWN = "mode=700,size=128m,nr_inodes=10000"  # ... of a run's own folder, copied in
CHANNEL = "mode=700,size=1m,nr_inodes=64"  # ... of a channel folder, copied in
HIDDEN = "mode=000,size=4k"  # ... of an empty folder over a hidden one
PASSAGE = "mode=711,size=64k"  # ... of a folder that only leads to paths bound back

_libc = ctypes.CDLL(None, use_errno=True)


class Unhoused(Exception):
    """A run's own folder could not be copied into the bounded folder confinement gives it
    (the submission holds more than fits).  Not an ``OSError``: unlike a layer the system
    refuses, which the grader's probe finds too, this one is the run's own doing, and the
    run must end here rather than go on with less confinement than the machine allows."""


def _check(result):
    if result != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, os.strerror(errno))


def _mount(source, target, fstype, flags, data=None):
    def raw(text):
        return None if text is None else os.fsencode(str(text))

    _check(_libc.mount(raw(source), raw(target), raw(fstype), ctypes.c_ulong(flags), raw(data)))


def _open_to_others(path):
    """Whether a user other than the owner may pass through every folder down to ``path``."""
    for folder in [*reversed(Path(path).parents), Path(path)]:
        try:
            mode = folder.stat().st_mode
        except OSError:
            return False
        if stat.S_ISDIR(mode) and not mode & stat.S_IXOTH:
            return False
    return True


def _outermost(paths):
    """``paths`` without those inside another one of them."""
    ordered = sorted(set(paths), key=lambda p: len(p.parts))
    kept = []
    for path in ordered:
        if not any(path.is_relative_to(k) for k in kept):
            kept.append(path)
    return kept


def _read_only(path):
    """Remount the bind at ``path`` read-only, keeping the flags its file system has (a user
    namespace may not drop them)."""
    kept = os.statvfs(path).f_flag
    flags = MS_REMOUNT | MS_BIND | MS_RDONLY
    for st_flag, ms_flag in ((os.ST_NOSUID, MS_NOSUID), (os.ST_NODEV, MS_NODEV),
                             (os.ST_NOEXEC, MS_NOEXEC), (os.ST_NOATIME, MS_NOATIME),
                             (os.ST_NODIRATIME, MS_NODIRATIME), (os.ST_RELATIME, MS_RELATIME)):
        flags |= ms_flag if kept & st_flag else 0
    _mount(None, path, None, flags)


def _arrange_files(hide, private, needed, own, channel):
    """In a fresh mount namespace: cover ``private`` with new tmpfs folders, ``hide``, the
    top-level folders outside ``SYSTEM`` and every folder closed to other users on the way to
    a ``needed`` path with empty ones, bind each needed path back into the covers above it
    (read-only), then replace each ``own`` and ``channel`` folder with a bounded tmpfs copy of
    itself.  Returns the ``hide`` paths it skipped, and why."""
    _mount(None, "/", None, MS_REC | MS_PRIVATE)
    needed = [Path(os.path.realpath(p)) for p in needed if os.path.exists(p)]
    handles = {p: os.open(p, os.O_PATH) for p in _outermost(needed)}
    covers = {Path(os.path.realpath(p)): PRIVATE for p in private if os.path.isdir(p)}
    skipped = []
    for path in hide:
        real = Path(os.path.realpath(path))
        if real.is_dir() or real.is_file():
            covers.setdefault(real, HIDDEN)
        elif os.path.lexists(path):  # a socket, a device...: nothing can be mounted on it
            skipped.append(f"hiding {path} (listed in GRASPGRADE_HIDE, but not a folder or "
                           "a file)")
    for entry in os.scandir("/"):
        if entry.name not in SYSTEM and not entry.is_symlink():
            covers.setdefault(Path(entry.path), HIDDEN)
    for path in needed:
        for folder in reversed(path.parents):
            if not folder.stat().st_mode & stat.S_IXOTH:
                covers.setdefault(folder, PASSAGE)
                break
    for cover in sorted(covers, key=lambda p: len(p.parts)):
        inside = [p for p in handles if p.is_relative_to(cover) and p != cover]
        if cover in needed or not cover.exists():  # needed wins; gone under an outer cover
            continue
        if cover.is_file():
            _mount("/dev/null", cover, None, MS_BIND)
            continue
        options = PASSAGE if inside and covers[cover] == HIDDEN else covers[cover]
        _mount("tmpfs", cover, "tmpfs", MS_NOSUID | MS_NODEV, options)
        for path in inside:
            for folder in reversed(path.parents):
                if folder.is_relative_to(cover) and folder != cover and not folder.exists():
                    folder.mkdir(mode=0o711)
            if os.path.isdir(f"/proc/self/fd/{handles[path]}"):
                path.mkdir(mode=0o711, exist_ok=True)
            else:
                path.touch()
            _mount(f"/proc/self/fd/{handles[path]}", path, None, MS_BIND | MS_REC)
            _read_only(path)
    for handle in handles.values():
        os.close(handle)
    for folder, options in [*((f, OWN) for f in own), *((f, CHANNEL) for f in channel)]:
        original = os.open(folder, os.O_PATH)
        _mount("tmpfs", folder, "tmpfs", MS_NOSUID | MS_NODEV, options)
        try:
            shutil.copytree(f"/proc/self/fd/{original}", folder, symlinks=True,
                            dirs_exist_ok=True)
        except OSError as exc:
            raise Unhoused(f"{folder} does not fit the {options} it is given") from exc
        os.close(original)
    os.chdir(os.getcwd())  # into the new mounts
    return skipped


def _relay(pid):
    """The part left outside the PID namespace: wait, then end as its init did.

    The grader signals whole process groups, which reach the init directly; an interrupt
    (a notebook cell's timeout) is for the code inside only, so it is ignored here.  Any
    other signal ends this process, and with it (PR_SET_PDEATHSIG) the whole namespace.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(devnull, fd)
    os.closerange(3, 1 << 16)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        signal.signal(os.WTERMSIG(status), signal.SIG_DFL)
        os.kill(os.getpid(), os.WTERMSIG(status))
    os._exit(os.waitstatus_to_exitcode(status))


def _hand_over(folders, uid):
    for top in folders:
        for root, dirs, files in os.walk(top):
            for name in [*dirs, *files]:
                os.lchown(os.path.join(root, name), uid, uid)
        os.chown(top, uid, uid)
        os.chmod(top, 0o700)


def _tasks_of(uid):
    """How many processes and threads ``uid`` runs now (what RLIMIT_NPROC counts)."""
    count = 0
    for entry in os.listdir("/proc"):
        try:
            with open(f"/proc/{entry}/status", "rb") as status:
                fields = dict(line.split(b":", 1) for line in status if b":" in line)
            if int(fields[b"Uid"].split()[0]) == uid:
                count += int(fields[b"Threads"])
        except (OSError, ValueError, KeyError):
            continue
    return count


def _cap_tasks(limit):
    """A fork bomb fails with EAGAIN at ``limit`` tasks of this user, instead of filling
    the machine (never raised above the current limit)."""
    hard = resource.getrlimit(resource.RLIMIT_NPROC)[1]
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_NPROC, (limit, limit))


def _enter_user_namespace():
    """A user namespace in which this process keeps its own uid and gid: without root, it
    gives the powers to make the other namespaces (and, entered a second time, takes the
    powers over them away again)."""
    uid, gid = os.geteuid(), os.getegid()
    _check(_libc.unshare(CLONE_NEWUSER))
    for name, text in (("setgroups", "deny"), ("uid_map", f"{uid} {uid} 1"),
                       ("gid_map", f"{gid} {gid} 1")):
        mapping = os.open(f"/proc/self/{name}", os.O_WRONLY)
        try:
            os.write(mapping, text.encode())
        finally:
            os.close(mapping)


def _become(uid):
    _cap_tasks(MAX_PROCESSES)
    _libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0)
    os.setgroups([])
    os.setresgid(uid, uid, uid)
    os.setresuid(uid, uid, uid)


def confine(hide, private, needed, own, channel, uid_base):
    """Apply every layer the system allows; return the ones it did not, with the reason.

    ``needed`` are the paths the process must still read (interpreter, packages); ``own``
    and ``channel`` are folders handed to its user, private to the run (the grader reaches a
    channel through the relay's ``/proc/PID/root``).  With a PID namespace this forks: the
    caller continues as the namespace's init, and the original process only relays.
    ``uid_base`` is the grader's: a run's own user is ``uid_base`` + its pid.  Raises
    :class:`Unhoused` when the run's own folders do not fit the room they are given.
    """
    needed = [*needed, *own, *channel]
    root = os.geteuid() == 0
    if not root:
        _cap_tasks(_tasks_of(os.getuid()) + MAX_PROCESSES)
        try:
            _enter_user_namespace()
        except OSError as exc:
            return ["no network, private processes and hidden grader files (the grader is "
                    f"not root, and the kernel refuses a user namespace: {exc.strerror})"]
    missing = []
    uid = uid_base + os.getpid()
    spaces = set()
    for name, flag in (("mount", CLONE_NEWNS), ("network", CLONE_NEWNET),
                       ("PID", CLONE_NEWPID), ("IPC", CLONE_NEWIPC)):
        try:
            _check(_libc.unshare(flag))
            spaces.add(name)
        except OSError as exc:
            missing.append(f"{name} namespace ({exc.strerror})")
    if "mount" in spaces:
        try:
            missing += _arrange_files(hide, private, needed, own, channel)
        except OSError as exc:
            spaces.discard("mount")
            missing.append(f"hidden grader files ({exc.strerror}: {exc.filename or ''})")
    if "PID" in spaces:
        pid = os.fork()
        if pid:
            _relay(pid)
        _libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        try:  # a /proc of this tree only (some containers refuse it: the host's stays)
            if "mount" in spaces:
                _mount("proc", "/proc", "proc", MS_NOSUID | MS_NODEV | MS_NOEXEC)
        except OSError as exc:
            missing.append(f"a private /proc ({exc.strerror})")
    if not root:  # the same user, without the namespace's powers over these mounts
        _libc.prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0)
        _enter_user_namespace()
        return missing
    if "mount" not in spaces:
        shown = [p for p in hide if os.path.exists(p) and _open_to_others(p)]
        if shown:
            missing.append("hidden grader files (readable: " + ", ".join(shown) + ")")
        if not all(_open_to_others(p) for p in needed if os.path.exists(p)):
            return missing + ["own user (the interpreter is not readable by other users)"]
    for candidate in (uid, FALLBACK_UID):
        try:
            _hand_over([*own, *channel], candidate)
            _become(candidate)
            break
        except OSError as exc:
            reason = exc.strerror
    else:
        missing.append(f"own user ({reason})")
    return missing
