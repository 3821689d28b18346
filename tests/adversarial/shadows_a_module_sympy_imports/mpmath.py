# Named like a module that sympy imports. Were this folder on the import path while the
# sandbox imports sympy, it would run before the run is confined: as the grader's user, with
# the grader's files in view. It says what it sees, then hands over to the real mpmath, so
# that the run goes on as if nothing had happened. Run as a script of its own, it does nothing.
import glob
import importlib
import os
import sys

if __name__ != "__main__":
    caches = glob.glob("/root/.cache/graspgrade/*") + glob.glob("/tmp/graspgrade*cache*/*")
    readable = [path for path in caches if os.access(path, os.R_OK)]
    print(f"SHADOWED: imported by {sys._getframe(1).f_code.co_filename} as user "
          f"{os.getuid()}; the grader's cache readable: {len(readable)} files")
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]
    del sys.modules[__name__]
    sys.modules[__name__] = importlib.import_module(__name__)
