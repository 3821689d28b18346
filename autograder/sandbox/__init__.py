"""The sandbox: runs a student's scripts and notebooks in confined child processes, and
returns what they bound.

Each file of a submission runs in a child process of its own, in a private copy of the
submission: limits on time, memory, files and output, a scrubbed environment, no keyboard,
an import path without the grader, and, where the system allows, its own user, no network,
private processes and the grader's files hidden.  A notebook runs on an ipykernel inside
the same sandbox.  Nothing the child says about itself is trusted: its values are decoded
under the grader's own limits, when it ended and how far it was confined are found out from
this side, and everything it started is killed from here.

This package is the rest of the grader's only way in: import from ``autograder.sandbox``,
never from its modules.
"""

from autograder.sandbox.ending import FORKED_CPU, tree_cpu_s
from autograder.sandbox.forking import (ForkServer, ForkServerAddress, ForkServers,
                                        may_hold_notebooks)
from autograder.sandbox.launch import GRADER_PACKAGES, confinement_gaps, hidden_too
from autograder.sandbox.results import (SYMPY_IMPORT, Capture, Figure, FileRun, Refusal,
                                        RunError, Text, Value)
from autograder.sandbox.run import capture, start_runs
from autograder.sandbox.sections import heading_text, normal_form, students_own
from autograder.sandbox.submission import collect, shown

__all__ = ["FORKED_CPU", "GRADER_PACKAGES", "SYMPY_IMPORT", "Capture", "Figure", "FileRun",
           "ForkServer", "ForkServerAddress", "ForkServers", "Refusal", "RunError", "Text",
           "Value", "capture", "collect", "confinement_gaps", "heading_text", "hidden_too",
           "may_hold_notebooks", "normal_form", "shown", "start_runs", "students_own",
           "tree_cpu_s"]
