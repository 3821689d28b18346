"""Inside the sandbox: executes one student file and reports what it assigned.

Started by :mod:`autograder.sandbox.run` as ``python -I -S harness.py CONFIG`` in a temporary
copy of the submission.  It limits its own memory, file size and time, blocks imports of the
grader's packages, confines itself (``confine.py``: own user, no network, private processes,
the grader's files hidden, where the system allows), runs the file as ``__main__``, then
encodes the module's values with the codec and writes them as JSON to the results pipe.  The
codec and ``confine.py`` are loaded by file path.  Nothing it prints is read as a verdict: stdout
is only kept as output.

On the portable path (``platform.py``: no Linux pieces, or ``GRASPGRADE_PORTABLE=1``) it
sets only the limits the platform allows, confines nothing, and writes its values to the
file ``results_file`` instead of an inherited pipe.

:func:`enter_sandbox` (or :func:`enter_portable`), :func:`classify` and :func:`encode_values`
are shared with the notebook kernel's harness (``kernel.py``), which loads this file by path;
``harness.py --serve`` is the fork server (``forkserver.py``), ``--probe`` the
grader's probe of what confinement this machine allows.  Like every module of ``inside/``,
it imports nothing of the grader's: the settings it is started with say all it needs.
"""

import ast
import builtins
import importlib.abc
import importlib.machinery
import importlib.util
import inspect
import json
import os
import signal
import sys
import traceback
import types
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: the portable path, which leaves descriptors where they are
    fcntl = None
try:
    import resource
except ImportError:  # Windows: the portable path, without resource limits
    resource = None

# The harness's own references, taken before student code can monkeypatch the modules.
dumps, _write, _exit, _getpid = json.dumps, os.write, os._exit, os.getpid

MAX_PAYLOAD = 32 * 1024 * 1024


class GraderTimeout(BaseException):
    """Raised by the alarm when the file's time is up (a BaseException: ``except Exception``
    in student code does not swallow it)."""


class ForbiddenImport(ImportError):
    """An import of the grader's own packages."""


class UndeclaredImport(ModuleNotFoundError):
    """An import, by student code, of a package the assignment does not let it use."""


ALWAYS = frozenset({"sympy", "mpmath"})
"""What student code may always import, besides Python's own modules."""


class _Imports(importlib.abc.MetaPathFinder):
    """Refuses the imports of the grader's packages (the settings' ``blocked``), and the
    imports student code itself makes of any package but Python's own, sympy, the
    assignment's ``packages`` and the modules beside the file.  What an allowed package
    imports in turn is its own business (matplotlib imports pyparsing): only the code that
    asks decides, found on the stack.

    As a finder it sees only modules not imported yet; :meth:`install` also puts it in
    front of ``__import__`` and ``importlib.import_module``, so that a package some other
    package has already imported (matplotlib's PIL, or anything a fork server preloaded) is
    refused to student code all the same: what a run may import never depends on what was
    imported before it."""

    def __init__(self, blocked, packages, installed):
        self.blocked = frozenset(blocked)
        self.allowed = ALWAYS | frozenset(packages)
        self.installed = tuple(os.path.join(os.path.realpath(p), "") for p in installed)
        self.free = self.allowed | sys.stdlib_module_names  # (checked first, at every import)
        self.checks = {f.__code__ for f in (self.find_spec, self._loaded_check,
                                            self._undeclared_check, self._asked_by_student)}

    def install(self):
        sys.meta_path.insert(0, self)
        load, load_module = builtins.__import__, importlib.import_module

        def checked_import(name, globals=None, locals=None, fromlist=(), level=0):
            if level == 0 and name.partition(".")[0] not in self.free:
                self._loaded_check(name)
            return load(name, globals, locals, fromlist, level)

        def checked_import_module(name, package=None):
            if not name.startswith(".") and name.partition(".")[0] not in self.free:
                self._loaded_check(name)
            return load_module(name, package)

        builtins.__import__, importlib.import_module = checked_import, checked_import_module
        self.checks |= {checked_import.__code__, checked_import_module.__code__}

    def find_spec(self, name, path=None, target=None):
        top = name.partition(".")[0]
        if top in self.blocked:
            raise ForbiddenImport(
                f"'{name}' is part of the grader and is not available to submissions")
        if path is None and top not in self.free:
            self._undeclared_check(top)
        return None

    def _loaded_check(self, name):
        """An import of ``name`` that the finder may never see (its package is loaded)."""
        top = name.partition(".")[0]
        if top in sys.modules:
            self._undeclared_check(top)

    def _undeclared_check(self, top):
        if (self._asked_by_student()
                and importlib.machinery.PathFinder.find_spec(top, [os.getcwd()]) is None):
            listed = "".join(f", {p}" for p in sorted(self.allowed - ALWAYS))
            raise UndeclaredImport(
                f"import {top}: a hand-in of this assignment may use Python's own modules, "
                f"sympy{listed} and the files beside it; {top} is not among them", name=top)

    def _asked_by_student(self):
        """Whether the code importing is the student's: the first frame on the stack that is
        neither the import system's nor these checks' (nor code made from a string, which
        answers for whoever ran it; an IPython cell is the student's) is in no installed
        package, nor Python's own."""
        frame = sys._getframe(1)
        while frame is not None:
            where = frame.f_code.co_filename
            made = where.startswith("<") and not where.startswith("<ipython-input")
            if not (made or frame.f_code in self.checks
                    or "importlib" in where.rsplit(os.sep, 2)):
                return not os.path.realpath(where).startswith(self.installed)
            frame = frame.f_back
        return False


MAX_FIGURES = 20
MAX_FIGURE_BYTES = 2 * 1024 * 1024
MAX_FIGURES_BYTES = 8 * 1024 * 1024  # of one file's figures together
MAX_FIGURE_PIXELS = 3000  # a side
FIGURES_TIME_S = 20  # to draw the figures left open when the script ends


class Figures:
    """The figures a script draws with matplotlib, kept as PNG: those open when it calls
    ``plt.show()`` (which saves them and closes them, instead of opening a window) and those
    still open when it ends.  At most ``MAX_FIGURES``, each at most ``MAX_FIGURE_PIXELS`` a
    side and ``MAX_FIGURE_BYTES``, ``MAX_FIGURES_BYTES`` in all; the rest are counted.
    ``lines``: for each kept figure, the line of the file ``script`` that showed it (None for
    one still open at the end, or shown from elsewhere)."""

    def __init__(self, script=None):
        self.kept, self.lines, self.dropped, self.size = [], [], 0, 0
        self.script = script

    def shown_at(self):
        """The line of the script whose call is running now (``plt.show()``), if any."""
        frame = sys._getframe(1)
        while frame is not None and frame.f_code.co_filename != self.script:
            frame = frame.f_back
        return None if frame is None else frame.f_lineno

    def save_open(self, line=None):
        import base64
        import io

        pyplot = sys.modules.get("matplotlib.pyplot")
        if pyplot is None:
            return
        for number in list(pyplot.get_fignums()):
            figure = pyplot.figure(number)
            try:
                if len(self.kept) >= MAX_FIGURES:
                    raise ValueError("too many figures")
                width, height = figure.get_size_inches()
                dpi = min(100.0, MAX_FIGURE_PIXELS / max(width, height, 0.01))
                buffer = io.BytesIO()
                figure.savefig(buffer, format="png", dpi=dpi)
                data = buffer.getvalue()
                if len(data) > MAX_FIGURE_BYTES or self.size + len(data) > MAX_FIGURES_BYTES:
                    raise ValueError("too large")
                self.kept.append(base64.b64encode(data).decode("ascii"))
                self.lines.append(line)
                self.size += len(data)
            except Exception:  # a figure that cannot be drawn, or one too many: counted
                self.dropped += 1
            finally:
                pyplot.close(figure)


class _PyplotShow(importlib.abc.MetaPathFinder):
    """Makes ``matplotlib.pyplot.show`` save the open figures (:class:`Figures`): a script's
    ``plt.show()`` then never waits for a window.  :meth:`install` hooks a pyplot already
    imported (a fork server preloads it), or else this finder, the pyplot imported later."""

    def __init__(self, figures):
        self.figures = figures

    def install(self):
        if "matplotlib.pyplot" in sys.modules:
            self.hook(sys.modules["matplotlib.pyplot"])
        else:
            sys.meta_path.insert(1, self)

    def hook(self, pyplot):
        figures = self.figures

        def show(*args, **kwargs):
            figures.save_open(figures.shown_at())

        show.__signature__ = inspect.signature(pyplot.show)  # (pyplot reads it)
        pyplot.show = show

    def find_spec(self, name, path=None, target=None):
        if name != "matplotlib.pyplot":
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            self.hook(module)

        spec.loader.exec_module = exec_module
        return spec


def _no_input(prompt=""):
    raise EOFError("input() is not available while grading: there is no keyboard. "
                   "Set the values in the script instead of asking for them.")


def _adopt_orphans():
    """Become a subreaper: processes the student starts and abandons (a daemon that
    double-forks into a session of its own) are re-parented here, so they can be killed."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(36, 1)  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        pass


def kill_descendants():
    """Kill every process this one started, adopted orphans included, and reap them."""
    if os.getpid() == 1:  # the init of a PID namespace of its own: everyone else in it
        try:
            os.kill(-1, signal.SIGKILL)
        except OSError:
            pass
        while True:
            try:
                os.waitpid(-1, 0)
            except ChildProcessError:
                return
    me = str(os.getpid())
    for _ in range(50):
        children = []
        for entry in os.listdir("/proc") if os.path.isdir("/proc") else ():
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat", "rb") as stat:
                    fields = stat.read().rsplit(b")", 1)[1].split()
            except OSError:
                continue
            if fields[1].decode() == me:
                children.append(int(entry))
        if not children:
            return
        for pid in children:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        for pid in children:
            try:
                os.waitpid(pid, 0)
            except OSError:
                pass


def _die_with_parent():
    """Ask Linux to kill this process when the grader process that started it dies, so
    that a killed grader never leaves student code running (elsewhere: the process-group
    kill at the end of the run still applies)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _limits(config):
    """The resource limits of a run: (what the note calls it, or None, resource, limits)."""
    memory, size = config["memory_bytes"], config["file_bytes"]
    found = [("a memory limit", "RLIMIT_AS", (memory, memory)),
             (None, "RLIMIT_CORE", (0, 0)),
             ("a limit on the size of files written", "RLIMIT_FSIZE", (size, size))]
    cpu = int(config.get("cpu_seconds", 0))
    if cpu:  # a backstop for when nothing outside is left to stop the process
        found.append(("a CPU-time backstop", "RLIMIT_CPU", (cpu, cpu + 1)))
    return found


def _limit(config):
    for _, name, limits in _limits(config):
        resource.setrlimit(getattr(resource, name), limits)
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # oversized writes fail instead of killing


def _limit_where_possible(config):
    """The portable path's :func:`_limit`: each limit the platform has and allows.  Returns
    the others, one line each for the grader's note."""
    refused = []
    for what, name, limits in _limits(config):
        if resource is None or not hasattr(resource, name):
            reason = "this platform has none"
        else:
            try:
                resource.setrlimit(getattr(resource, name), limits)
                continue
            except (OSError, ValueError) as exc:
                reason = f"the system refused it: {exc}"
        if what:
            refused.append(f"{what} ({reason})")
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return refused


def _load(name, path):
    """A module of the grader's, loaded from its file (the grader's packages stay hidden)."""
    spec = importlib.util.spec_from_file_location(f"_graspgrade_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _student_traceback(exc, root):
    """The student's own frames of ``exc``'s traceback, the grader's frames removed, and
    those of code with no file (``<frozen importlib._bootstrap>``, an ``exec``'s string)."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__)
              if not f.filename.startswith("<")
              and Path(f.filename).resolve().is_relative_to(root)]
    line = frames[-1].lineno if frames else None
    for frame in frames:
        frame.filename = os.path.relpath(frame.filename, root)
    text = "".join(traceback.format_list(frames))
    head = "Traceback (most recent call last, your code only):\n" if frames else ""
    tail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return head + text + tail, line


def classify(exc, root, limit_s):
    if isinstance(exc, GraderTimeout):
        message, line = _student_traceback(exc, root)
        where = f" (it was at line {line})" if line else ""
        return {"kind": "timeout", "line": line,
                "message": f"stopped after {limit_s:g} s without finishing{where}: "
                           "look for a loop that never ends, or a very slow simplify()"}
    if isinstance(exc, SystemExit):
        _, line = _student_traceback(exc, root)
        return {"kind": "exception", "line": line,
                "message": f"the script called sys.exit({exc.code!r})"
                           + (f" at line {line}" if line else "")
                           + "; what it had assigned before that was graded"}
    message, line = _student_traceback(exc, root)
    if isinstance(exc, MemoryError):
        limit = resource.getrlimit(resource.RLIMIT_AS)[0] if resource else -1
        return {"kind": "memory", "line": line,
                "message": "ran out of memory"
                           + (f" (the limit is {limit >> 20} MiB)"
                              if 0 < limit != resource.RLIM_INFINITY else "")
                           + (f" at line {line}" if line else "")}
    if isinstance(exc, (ForbiddenImport, UndeclaredImport)):
        return {"kind": "forbidden", "line": line, "message": message}
    if isinstance(exc, SyntaxError) and not line:
        lineno = exc.lineno
        detail = f"{exc.msg} (line {lineno}"
        detail += f", column {exc.offset})" if exc.offset else ")"
        if exc.text:
            detail += "\n    " + exc.text.rstrip()
        return {"kind": "syntax", "line": lineno, "message": detail}
    return {"kind": "exception", "line": line, "message": message}


def encode_values(namespace, codec, names=None):
    """Encode the answer-like values of ``namespace`` (only ``names``, when given).

    Returns the encoded values and the refused ones, by name with the reason, so that a
    student whose ``Kbtotal`` cannot be read is told why rather than that it is missing."""
    found, refused = [], []
    for name in list(namespace if names is None else names):
        value = namespace.get(name)
        if name.startswith("__") or isinstance(value, (types.ModuleType, types.FunctionType,
                                                       types.BuiltinFunctionType, type)):
            continue
        try:
            found.append({"name": str(name), "tree": codec.encode(value)})
        except Exception as exc:  # values the codec does not read are not answers
            if len(refused) < codec.MAX_VALUES:
                refused.append({"name": str(name), "reason": str(exc)[:300]})
        if len(found) >= codec.MAX_VALUES:
            break
    return found, refused


MAX_OVERWRITTEN = 200
RECORDER = "__graspgrade_rebound__"
PYTHON_RECURSION_LIMIT = sys.getrecursionlimit()
"""The interpreter's own limit, before anything here changes it."""


class _Rebinding(ast.NodeTransformer):
    """After every statement that binds names at module level (in ``if``, ``for``, ``with``
    and ``try`` blocks too, not inside functions or classes), a call that reports them."""

    SCOPES = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)

    def generic_visit(self, node):
        if isinstance(node, self.SCOPES):
            return node
        for field, value in ast.iter_fields(node):
            if isinstance(value, list) and value and isinstance(value[0], ast.stmt):
                setattr(node, field, [out for stmt in value for out in self._with_call(stmt)])
        return node

    def _with_call(self, stmt):
        self.visit(stmt)
        names = sorted(self._bound(stmt))
        if not names or isinstance(stmt, ast.ImportFrom) and stmt.module == "__future__":
            return [stmt]
        call = ast.Expr(ast.Call(ast.Name(RECORDER, ast.Load()),
                                 [ast.List([ast.Constant(n) for n in names], ast.Load()),
                                  ast.Constant(stmt.lineno)], []))
        return [stmt, ast.fix_missing_locations(ast.copy_location(call, stmt))]

    def _bound(self, stmt):
        """The names ``stmt`` itself binds or deletes (not those of its nested blocks)."""
        if isinstance(stmt, (ast.Import, ast.ImportFrom)):
            return {(a.asname or a.name).split(".")[0] for a in stmt.names if a.name != "*"}
        if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            return set()
        targets = {ast.Assign: lambda s: s.targets, ast.AugAssign: lambda s: [s.target],
                   ast.AnnAssign: lambda s: [s.target], ast.Delete: lambda s: s.targets,
                   ast.For: lambda s: [s.target], ast.AsyncFor: lambda s: [s.target],
                   ast.With: lambda s: [i.optional_vars for i in s.items if i.optional_vars]}
        found = targets.get(type(stmt), lambda s: [])(stmt)
        return {n.id for t in found for n in ast.walk(t) if isinstance(n, ast.Name)}


def squashed(name):
    """A name as answer names are compared: letters and digits only, lower case."""
    return "".join(c for c in name if c.isalnum()).lower()


def _kept_when_replaced(name, value, answer_names):
    """Whether a value a later statement replaces is kept as a candidate answer: a sympy
    matrix under any name, or a number or numpy array under one of the assignment's answer
    names (``fint = 1.12`` for one part, then ``fint = 1.0`` for the next)."""
    if name.startswith("_"):
        return False
    module = type(value).__module__
    if hasattr(value, "shape") and module.startswith("sympy"):
        return True
    if squashed(name) not in answer_names:
        return False
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return True
    return module.startswith("numpy") or module.startswith("sympy") and bool(
        getattr(value, "is_number", False))


def run_statements(source, filename, namespace, overwritten, encode, answer_names=(),
                   starting=lambda: None, lines=None):
    """Run a script in ``namespace`` as Python would, appending to ``overwritten`` each value
    a later statement replaced (or deleted) that :func:`_kept_when_replaced` keeps, encoded
    at once by ``encode`` and given the ``line`` of the statement that had bound it;
    ``lines`` (a dict) is left with the line that last bound each name; ``starting`` is
    called once it has parsed, as it starts.

    A script edited for the next question often reassigns its answer (``Kbtotal`` for Q1,
    then for Q2; ``fint`` for Part 1, then for Part 2); each value it held is a candidate
    answer of its own."""
    tree = _Rebinding().visit(ast.parse(source, filename))
    code = compile(tree, filename, "exec", dont_inherit=True)
    current = {}
    lines = {} if lines is None else lines
    answer_names = frozenset(answer_names)

    def rebound(names, line):
        for name in names:
            old, new = current.get(name), namespace.get(name)
            # (a number assigned again is a value of its own even when it is the same
            # object: ``fint = 1.12`` in Part 1 and again in Part 2 share one constant)
            again = old is not new or isinstance(old, (int, float))
            if (old is not None and again and len(overwritten) < MAX_OVERWRITTEN
                    and _kept_when_replaced(name, old, answer_names)):
                try:
                    overwritten.extend(dict(item, line=lines.get(name))
                                       for item in encode({name: old}))
                except Exception:  # a value the codec does not read is no answer
                    pass
            current[name] = new
            lines[name] = line

    namespace[RECORDER] = rebound
    # The script's frames get the same depth however deep this call lies (a fork server's
    # loop is a frame deeper than a fresh interpreter): a runaway recursion stops at the
    # same depth, and its traceback repeats the same count of lines, on every path.
    sys.setrecursionlimit(PYTHON_RECURSION_LIMIT + _depth())
    starting()
    exec(code, namespace)


def _depth():
    """How many frames the stack holds below the caller's, the caller's own included."""
    frame, depth = sys._getframe(1), 0
    while frame is not None:
        frame, depth = frame.f_back, depth + 1
    return depth


def write_all(fd, data):
    """Write all of ``data`` to ``fd`` (with the harness's own ``os.write``)."""
    view = memoryview(data)
    while view:
        view = view[_write(fd, view):]


def hide_descriptor(fd):
    """Move ``fd`` out of the way of blind writes to low descriptors, and out of any
    process the student starts; return its new number.  (Without ``fcntl``, on Windows, it
    stays: descriptors are not inherited there.)"""
    if fcntl is None:
        return fd
    hidden = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 700)
    os.close(fd)
    return hidden


def _import_path(config):
    """The import path the sandbox prepares with: Python's own modules and the installed
    packages, never the student's folder.  Were that folder on it while sympy is imported,
    a file there named like a module sympy imports (mpmath.py) would run before the
    process is confined, as the grader's user; it joins once nothing is left to import but
    for student code (:func:`_student_path`)."""
    sys.path[:] = [p for p in sys.path if p] + config["path"]


def _student_path():
    """The student's folder, first on the import path, as ``python file.py`` puts it."""
    sys.path.insert(0, str(Path.cwd().resolve()))


def _prepare(config):
    """The part of the sandbox a fork server can set up once: import path, blocker, no
    keyboard, and the codec, loaded while the grader's files can still be read."""
    _import_path(config)
    installed = [*config["path"], os.path.dirname(os.__file__), sys.prefix, sys.base_prefix,
                 os.path.dirname(os.path.realpath(__file__))]  # (this harness, reading a PDF)
    _Imports(config["blocked"], config["packages"], installed).install()
    builtins.input = _no_input
    return _load("codec", config["codec"])


def _confinement_module(config):
    return _load("confine", config["confine"]["module"])


UNHOUSED = ("the hand-in's files did not fit the folder a confined run is given, so none of "
            "its code was run: hand in fewer files and folders")


def confine(config, confinement, results_fd=None):
    """Own user, no network, private processes, grader files hidden, where the system
    allows; returns what it did not allow.  May fork (see ``confine.confine``).  Where the
    run's own folders do not fit the room they are given, it ends here, before any student
    code, never less confined than the machine allows: a run with a results channel
    (``results_fd``) says why in it, as its error (an exit status would not do: the
    student's code can end with any)."""
    work = str(Path.cwd())
    own = list(dict.fromkeys([work, os.environ.get("TMPDIR", work)]))
    # the interpreter's installation, and the virtual environment it may be started from
    interpreter = os.path.dirname(os.path.realpath(sys.executable))
    environment = os.path.dirname(os.path.dirname(sys.executable))
    needed = [p for p in sys.path if os.path.exists(p)] + [
        sys.prefix, sys.base_prefix, sys.exec_prefix, interpreter, environment]
    settings = config["confine"]
    try:
        return confinement.confine(settings["hide"], settings["private"], needed, own,
                                   settings.get("channel", []), settings["uid_base"])
    except confinement.Unhoused:
        if results_fd is not None:
            write_all(results_fd, dumps({"values": [], "error": {
                "kind": "unreadable", "line": None, "message": UNHOUSED}}).encode())
        _exit(1)


def preload(names, optional=()):
    """Import the modules ``names`` (the installed packages' ones only: the student's folder
    is not on the import path yet), as a fork server does once for all its runs, and those
    of ``optional`` that import (one that does not is left for a run to fail on itself)."""
    for name in ("sympy", *names):
        importlib.import_module(name)
    for name in optional:
        try:
            importlib.import_module(name)
        except Exception:
            pass


def enter_sandbox(config, modules=(), results_fd=None):
    """Limits, confinement (which ends a run it cannot house, saying so in ``results_fd``),
    the import path without the grader, no keyboard, the ``modules`` a fork server would have
    imported (:func:`preload`); returns the codec module.  What confinement did not apply is
    not reported from here: a process that runs student code is never believed about it (the
    grader probes for it, ``--probe``)."""
    _die_with_parent()
    _adopt_orphans()
    _limit(config)
    codec = _prepare(config)
    preload(modules, config.get("preload", ()))
    confine(config, _confinement_module(config), results_fd)
    _student_path()
    return codec


def enter_portable(config: dict, modules=()) -> types.ModuleType:
    """The portable sandbox: the limits the platform allows (the grader's probe names the
    others), the import path without the grader, no keyboard, the ``modules`` preloaded;
    returns the codec module."""
    _limit_where_possible(config)
    codec = _prepare(config)
    preload(modules, config.get("preload", ()))
    _student_path()
    return codec


def _timeout(*_):
    raise GraderTimeout()


def _alarm(seconds, wall=None):
    """Raise :class:`GraderTimeout` in this, the main, thread once the run has used
    ``seconds`` of CPU time, or ``wall`` seconds (default: ``seconds``) have passed on the
    clock, whichever comes first; returns what disarms it.  CPU time is what makes a verdict
    the same on a busy machine; the clock is the backstop for a run that waits rather than
    computes.  With interval timers where the platform has them; elsewhere (Windows) a timer
    thread interrupts the main thread after ``seconds`` on the clock, whose SIGINT handler
    raises it instead (a Ctrl-C never reaches a run: it has a process group of its own)."""
    if hasattr(signal, "setitimer"):
        signal.signal(signal.SIGPROF, _timeout)
        signal.signal(signal.SIGALRM, _timeout)
        signal.setitimer(signal.ITIMER_PROF, seconds)
        signal.setitimer(signal.ITIMER_REAL, wall or seconds)

        def disarm():
            signal.setitimer(signal.ITIMER_PROF, 0)
            signal.setitimer(signal.ITIMER_REAL, 0)
        return disarm
    import _thread
    import threading

    signal.signal(signal.SIGINT, _timeout)
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.daemon = True
    timer.start()
    return timer.cancel


def run_file(config, results_fd, codec):
    """Run the student's file as ``__main__``, then report its values; never returns."""
    root = Path.cwd().resolve()
    target = config["file"]
    module = types.ModuleType("__main__")
    module.__file__ = str(root / target)
    module.__builtins__ = builtins
    sys.modules["__main__"] = module
    sys.argv = [target]
    error = None
    figures = Figures(str(root / target))
    _PyplotShow(figures).install()
    disarm = _alarm(config["time_limit"], config["wall_limit"])
    harness = os.getpid()
    overwritten, lines = [], {}
    source = Path(target).read_bytes()
    if target.lower().endswith((".md", ".markdown")):  # a write-up: its Python blocks
        source = code_blocks(source.decode("utf-8", "replace")).encode()
    try:
        run_statements(source, str(root / target), module.__dict__,
                       overwritten, lambda found: encode_values(found, codec)[0],
                       config.get("answer_names", ()),
                       lambda: write_all(results_fd, config["started"].encode()), lines)
    except SystemExit as exc:
        if exc.code not in (None, 0):
            error = classify(exc, root, config["time_limit"])
    except BaseException as exc:  # everything the student's code can raise is reported
        error = classify(exc, root, config["time_limit"])
    finally:
        disarm()
    if _getpid() != harness:  # a process the student forked, back here: it reports nothing
        _exit(0)
    kill_descendants()  # nothing the student started outlives the run
    if error is None or error["kind"] not in ("timeout", "memory"):
        disarm = _alarm(FIGURES_TIME_S)
        try:
            figures.save_open()
        except BaseException:  # drawing the figures ran out of time: they are not kept
            figures.dropped += 1
        finally:
            disarm()

    try:
        values, refused = encode_values(module.__dict__, codec)
        values = overwritten[:codec.MAX_VALUES - len(values)] + [
            dict(item, line=lines.get(item["name"])) for item in values]
    except BaseException as exc:  # e.g. memory already exhausted
        values, refused = [], []
        error = error or {"kind": "exception", "line": None,
                          "message": f"its values could not be read: {exc!r}"}
    payload = dumps({"values": values, "refused": refused, "error": error,
                     "figures": figures.kept, "figure_lines": figures.lines,
                     "figures_dropped": figures.dropped}).encode()
    if len(payload) > MAX_PAYLOAD:
        payload = dumps({"values": [], "error": {
            "kind": "output-limit", "line": None,
            "message": "its values are too large to read (over 32 MB)"}}).encode()
    write_all(results_fd, payload)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:
            pass
    _exit(0)


MAX_PDF_PAGES = 60
MAX_PDF_CHARS = 200_000


def read_pdf(path):
    """The text of a PDF write-up, page by page (at most ``MAX_PDF_PAGES`` pages and
    ``MAX_PDF_CHARS`` characters), read with pypdf inside the sandbox's limits: a hostile
    PDF costs this process, never the grader."""
    from pypdf import PdfReader

    reader = PdfReader(path)
    pages, size = [], 0
    for page in list(reader.pages)[:MAX_PDF_PAGES]:
        text = page.extract_text() or ""
        pages.append(text[:MAX_PDF_CHARS - size])
        size += len(pages[-1])
        if size >= MAX_PDF_CHARS:
            break
    return pages


def read_file(config, results_fd):
    """Report the text of the write-up ``config["file"]`` (a PDF); never returns."""
    disarm = _alarm(config["time_limit"], config["wall_limit"])
    try:
        payload = {"text": read_pdf(config["file"]), "error": None}
    except BaseException as exc:  # a PDF pypdf cannot read, or one that takes too long
        kind = "timeout" if isinstance(exc, GraderTimeout) else "unreadable"
        payload = {"text": [], "error": {"kind": kind, "line": None, "message": (
            "reading it took too long" if kind == "timeout" else
            f"it is no PDF that can be read ({type(exc).__name__}: {str(exc)[:200]})")}}
    finally:
        disarm()
    write_all(results_fd, dumps(payload).encode())
    _exit(0)


def code_blocks(text):
    """The fenced Python blocks of a Markdown write-up, in order, as one script; its other
    lines are left blank, so that a line number is the write-up's own."""
    lines, fenced, python = [], False, False
    for line in text.splitlines():
        stripped = line.lstrip()
        if stripped.startswith(("```", "~~~")):
            if fenced:
                fenced = python = False
            else:
                fenced = True
                python = stripped[3:].strip().lower() in ("python", "py", "python3", "")
            lines.append("")
            continue
        lines.append(line if fenced and python else "")
    return "\n".join(lines) + "\n"


def main():
    config = json.loads(sys.argv[1])
    if config["portable"]:
        results_fd = hide_descriptor(os.open(config["results_file"], os.O_WRONLY | os.O_CREAT
                                             | os.O_TRUNC | getattr(os, "O_BINARY", 0), 0o600))
        codec = enter_portable(config)
    else:
        results_fd = hide_descriptor(config["results_fd"])
        codec = enter_sandbox(config, results_fd=results_fd)
    if config.get("read"):
        read_file(config, results_fd)
    run_file(config, results_fd, codec)


def probe(config):
    """Confine this process as a run would be (on the portable path: limit it), and print
    what the system did not allow (for the grader's notice; no student code runs, and sympy
    is not imported)."""
    if config["portable"]:
        gaps = _limit_where_possible(config)
    else:
        _import_path(config)
        gaps = confine(config, _confinement_module(config))
    sys.stdout.write(json.dumps(gaps))


if __name__ == "__main__":
    if sys.argv[1] == "--serve":
        _load("forkserver", Path(__file__).with_name("forkserver.py")).serve(
            json.loads(sys.argv[2]), sys.modules[__name__], run_file)
    elif sys.argv[1] == "--probe":
        probe(json.loads(sys.argv[2]))
    else:
        main()
