"""What a run brings back: the values, refusals and errors of each file, and the grader's
own limits on reading them (:class:`Decoder`), whatever the sandbox claims.

Both runners, scripts (:mod:`autograder.sandbox.run`) and notebooks
(:mod:`autograder.sandbox.notebooks`), build these; this module imports neither.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

MAX_REFUSALS = 200
SYMPY_IMPORT = threading.Lock()
"""Held while sympy may be imported for the first time with runs going: by a run's thread
decoding its values, and by the pipeline's main thread importing its stages meanwhile.
Two threads importing sympy at once can trip CPython's import deadlock detection, which then
hands one of them a half-imported sympy (gh-83065); a syntax error's run ends that soon."""


@dataclass(frozen=True)
class RunError:
    """Something that went wrong with one file, in words a student can act on."""

    file: str
    kind: str  # syntax|exception|timeout|memory|output-limit|forbidden|invalid-notebook|unreadable
    message: str
    line: int | None = None
    cell: int | None = None  # notebooks: the cell (0-based) and its question section
    section: str | None = None


@dataclass(frozen=True)
class Value:
    """One value a file left behind, decoded into a fresh sympy object."""

    file: str
    name: str
    value: Any
    cell: int | None = None  # notebooks: the cell that left the value, and its section
    section: str | None = None


@dataclass(frozen=True)
class Refusal:
    """A value the sandbox would not encode (too big, contains itself, not maths), by name."""

    file: str
    name: str
    reason: str
    cell: int | None = None
    section: str | None = None


def refusals(rel: str, items: object, cell: int | None = None,
             section: str | None = None) -> list[Refusal]:
    """The well-formed entries of a sandbox report's ``refused`` list."""
    return [Refusal(rel, str(item["name"])[:200], str(item["reason"])[:300], cell, section)
            for item in (items if isinstance(items, list) else [])[:MAX_REFUSALS]
            if isinstance(item, dict) and "name" in item and "reason" in item]


@dataclass(frozen=True)
class FileRun:
    file: str
    values: tuple[Value, ...]
    errors: tuple[RunError, ...]
    output: str
    output_dropped: int
    seconds: float
    executed: str | None = None  # notebooks: the executed notebook, outputs filled in
    refused: tuple[Refusal, ...] = ()


@dataclass(frozen=True)
class Capture:
    """Everything the run stage learned about a submission."""

    submission: str
    runs: tuple[FileRun, ...]
    problems: tuple[RunError, ...]

    @property
    def errors(self) -> list[RunError]:
        return list(self.problems) + [e for run in self.runs for e in run.errors]

    @property
    def values(self) -> list[Value]:
        return [v for run in self.runs for v in run.values]

    @property
    def refused(self) -> list[Refusal]:
        return [r for run in self.runs for r in run.refused]


class Decoder:
    """The grader's own limits on what one file sends back, whatever the sandbox claims.

    Values past the first ``codec.MAX_VALUES`` of a payload (``limit``) are not read, and
    named in one error on the file; a value over one of the codec's limits (nodes, digits,
    exponent; nodes of the whole file) is refused by name, with the limit, like the values
    the sandbox itself refuses.
    """

    def __init__(self, rel: str, limit: int | None = None) -> None:
        with SYMPY_IMPORT:
            # (imports sympy: here, once the children have started)
            from autograder.sandbox.inside import codec

        self.codec, self.rel = codec, rel
        self.limit = limit or codec.MAX_VALUES
        self.nodes = codec.MAX_FILE_NODES  # left for the file's values
        self.count = self.skipped = 0
        self.first_skipped = ""

    def decode(self, trees: object, cell: int | None = None, section: str | None = None
               ) -> tuple[list[Value], list[Refusal]]:
        values: list[Value] = []
        refused: list[Refusal] = []
        for item in trees if isinstance(trees, list) else []:
            if not isinstance(item, dict) or "tree" not in item:
                continue  # a value the grader cannot rebuild is not an answer
            name = str(item.get("name"))[:200]
            if self.count >= self.limit:
                self.first_skipped = self.first_skipped or name
                self.skipped += 1
                continue
            self.count += 1
            budget = self.codec.Budget(min(self.codec.MAX_NODES, self.nodes),
                                       whole_file=self.nodes < self.codec.MAX_NODES)
            try:
                values.append(Value(self.rel, name, self.codec.decode(item["tree"], budget),
                                    cell, section))
            except self.codec.CodecError as exc:
                refused.append(Refusal(self.rel, name, str(exc)[:300], cell, section))
            except (KeyError, TypeError, ValueError, RecursionError):
                pass
            self.nodes -= budget.nodes
        return values, refused

    def errors(self) -> list[RunError]:
        if not self.skipped:
            return []
        return [RunError(self.rel, "output-limit",
                         f"it sent back {self.count + self.skipped:,} values, and the grader "
                         f"reads at most {self.limit:,} values (the limit): "
                         f"'{self.first_skipped}' and the {self.skipped - 1:,} after it were "
                         "not read")]
