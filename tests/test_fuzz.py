"""Fuzzing the whole grader (hypothesis): random bytes, and random mutations of real
submissions, as scripts and as notebooks, never raise out of ``grade`` and always give a
report with known error kinds, a score within bounds, and every format renderable."""

import dataclasses
import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from autograder.authoring.assignment import load_assignment
from autograder.grading.pipeline import grade
from autograder.report.render import SUFFIXES, render_report
from autograder.sandbox import ForkServers
from conftest import FIXTURES, SAMPLES, SHORT

ASSIGNMENT = dataclasses.replace(load_assignment(), limits=SHORT)
KINDS = {"syntax", "exception", "timeout", "memory", "output-limit", "forbidden",
         "invalid-notebook", "unreadable"}
SCRIPTS = [SAMPLES / "dave_paper_notation.py", SAMPLES / "carol.py",
           FIXTURES / "correct" / "q2_three_springs.py"]
NOTEBOOK = FIXTURES / "notebooks" / "sections_reuse_names.ipynb"


def fuzz(examples: int) -> settings:
    """Each example starts sandboxed processes, so: few examples, and no deadline."""
    return settings(max_examples=examples, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def servers():
    """The addresses of fork servers of scripts and of kernels, as a batch has: the examples
    are of reading and judging what a run gives, not of how the run starts."""
    with ForkServers(ASSIGNMENT.limits.packages, notebooks=True) as started:
        yield started.addresses


def graded(data: bytes, name: str, servers):
    fork_server, kernel_server = servers()
    with tempfile.TemporaryDirectory(prefix="graspgrade-fuzz-") as folder:
        path = Path(folder) / name
        path.write_bytes(data)
        report = grade(path, ASSIGNMENT, fork_server=fork_server, kernel_server=kernel_server)
    assert {e.kind for e in report.errors} <= KINDS
    assert 0 <= report.score <= sum(q.points for q in ASSIGNMENT.questions)  # bonus included
    assert report.max_score == sum(q.points for q in ASSIGNMENT.questions if not q.bonus)
    for fmt in SUFFIXES.values():
        assert render_report(report, fmt)
    return report


@st.composite
def mutated(draw, original: bytes) -> bytes:
    """``original`` after a few random edits: cuts, insertions, flipped bytes, repeats."""
    data = bytearray(original)
    for _ in range(draw(st.integers(1, 4))):
        start = draw(st.integers(0, len(data)))
        end = draw(st.integers(start, min(len(data), start + 200)))
        edit = draw(st.sampled_from(["cut", "insert", "flip", "repeat"]))
        if edit == "cut":
            del data[start:end]
        elif edit == "insert":
            data[start:start] = draw(st.binary(max_size=40))
        elif edit == "flip" and start < len(data):
            data[start] ^= draw(st.integers(1, 255))
        else:
            data[start:start] = data[start:end]
    return bytes(data)


@fuzz(25)
@given(data=st.binary(max_size=2000))
def test_random_bytes_as_a_script(data, servers):
    graded(data, "Kb.py", servers)


@fuzz(40)
@given(data=st.sampled_from(SCRIPTS).flatmap(lambda p: mutated(p.read_bytes())))
def test_mutated_real_scripts(data, servers):
    graded(data, "Kb.py", servers)


@pytest.mark.filterwarnings("ignore:Cell is missing an id field")  # a mutation's, to developers
@fuzz(20)
@given(data=mutated(NOTEBOOK.read_bytes()))
def test_mutated_notebook_files(data, servers):
    graded(data, "work.ipynb", servers)


JSON = st.recursive(st.none() | st.booleans() | st.integers() | st.text(max_size=20),
                    lambda inner: st.lists(inner, max_size=4)
                    | st.dictionaries(st.text(max_size=8), inner, max_size=4), max_leaves=12)


@fuzz(10)
@given(cell=st.integers(0, 50), key=st.sampled_from(["source", "cell_type", "metadata",
                                                     "outputs", "execution_count", "id"]),
       value=JSON)
def test_notebooks_with_a_cell_field_replaced(servers, cell, key, value):
    """Valid JSON throughout, but not always a valid notebook: any field of any cell may
    hold any JSON value."""
    notebook = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    target = notebook["cells"][cell % len(notebook["cells"])]
    target[key] = value
    graded(json.dumps(notebook).encode(), "work.ipynb", servers)
