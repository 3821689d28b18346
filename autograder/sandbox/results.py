"""What a run brings back: the values, refusals and errors of each file, and the grader's
own limits on reading them (:class:`Decoder`), whatever the sandbox claims.

Both runners, scripts (:mod:`autograder.sandbox.run`) and notebooks
(:mod:`autograder.sandbox.notebooks`), build these; this module imports neither.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass, replace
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


MAX_FIGURES = 20
MAX_FIGURE_BYTES = 2 * 1024 * 1024
MAX_FIGURES_BYTES = 8 * 1024 * 1024  # of one file's figures together
MAX_SUBMISSION_FIGURES_BYTES = 16 * 1024 * 1024  # of all a submission's
PNG = b"\x89PNG\r\n\x1a\n"


@dataclass(frozen=True)
class Figure:
    """A plot a file drew: a PNG image, which cell of a notebook drew it, its number."""

    file: str
    number: int  # 1-based, per file
    png: bytes
    cell: int | None = None  # notebooks: the cell that drew it, and its question section
    section: str | None = None


def section_at(lines: Sequence[str | None], line: object) -> str | None:
    """The question section of a script's ``line`` (1-based), given each line's (``lines``);
    None for a line the script does not have, or that is no line number at all."""
    ok = isinstance(line, int) and 0 < line <= len(lines)
    return lines[line - 1] if ok else None


def figures(rel: str, items: object, cell: int | None = None, first: int = 1,
            section: str | None = None, room: int = MAX_FIGURES_BYTES,
            lines: Sequence[str | None] = (), shown: object = None) -> list[Figure]:
    """The well-formed figures of a sandbox report (base64 PNGs), each checked to be a PNG
    within the grader's own size limit, at most ``MAX_FIGURES`` and ``room`` bytes in all
    (a file's, ``MAX_FIGURES_BYTES``: the sandbox's own limit, which a run can forge).
    Each is of the question ``section``; or, given the section of each line of a script
    (``lines``) and the line that showed each figure (``shown``), of that line's."""
    import base64
    import binascii

    found = []
    shown = shown if isinstance(shown, list) else []
    for index, item in enumerate((items if isinstance(items, list) else [])[:MAX_FIGURES]):
        where = section_at(lines, shown[index] if index < len(shown) else None) if lines \
            else section
        if not isinstance(item, str) or len(item) > MAX_FIGURE_BYTES * 4 // 3 + 4:
            continue
        try:
            data = base64.b64decode(item, validate=True)
        except (binascii.Error, ValueError):
            continue
        if data.startswith(PNG) and len(data) <= room:
            room -= len(data)
            found.append(Figure(rel, first + len(found), data, cell, where))
    return found


class FigureRoom:
    """What is left of ``MAX_SUBMISSION_FIGURES_BYTES`` for one submission's figures, taken
    by its runs as they finish (from several threads): a hand-in of 2,000 files, each
    sending its 8 MB, would hold 16 GB."""

    def __init__(self) -> None:
        self.left, self._lock = MAX_SUBMISSION_FIGURES_BYTES, threading.Lock()

    def fit(self, run: "FileRun") -> "FileRun":
        """``run`` with the figures that still fit, those that do not counted as dropped."""
        with self._lock:
            kept = []
            for figure in run.figures:
                if len(figure.png) <= self.left:
                    self.left -= len(figure.png)
                    kept.append(figure)
        if len(kept) == len(run.figures):
            return run
        return replace(run, figures=tuple(kept),
                       figures_dropped=run.figures_dropped + len(run.figures) - len(kept))


MAX_DOCUMENT_BYTES = 20 * 1024 * 1024
"""Of a PDF write-up, what is kept to be linked from the report (a larger one is named only)."""
MAX_TEXT = 20_000
"""Characters of one written passage kept (a written answer longer than that is cut)."""


@dataclass(frozen=True)
class Text:
    """A passage of a hand-in's prose that names a question: a notebook's markdown cell under
    the question's heading, a write-up's section, or a script's comment labelled with it."""

    file: str
    section: str  # the question it is under
    text: str
    cell: int | None = None
    where: str = "section"  # notebook | write-up | pdf | comment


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
    figures: tuple[Figure, ...] = ()
    figures_dropped: int = 0  # figures it drew beyond the limits, not kept
    texts: tuple[Text, ...] = ()  # its prose, by the question it names
    document: bytes | None = None  # a PDF write-up as handed in, for a person to open
    headings: frozenset[str] = frozenset()  # the questions its headings (its sections) name


@dataclass(frozen=True)
class Capture:
    """Everything the run stage learned about a submission."""

    submission: str
    runs: tuple[FileRun, ...]
    problems: tuple[RunError, ...]
    notices: tuple[str, ...] = ()  # the hand-in's files that were neither run nor read, why

    @property
    def errors(self) -> list[RunError]:
        return list(self.problems) + [e for run in self.runs for e in run.errors]

    @property
    def values(self) -> list[Value]:
        return [v for run in self.runs for v in run.values]

    @property
    def headed(self) -> set[tuple[str, str]]:
        """(file, question) for each question a heading of a file names (a notebook's, or a
        script's: see :func:`autograder.sandbox.sections.script_sections`)."""
        return {(run.file, q) for run in self.runs for q in run.headings}

    @property
    def refused(self) -> list[Refusal]:
        return [r for run in self.runs for r in run.refused]

    @property
    def figures(self) -> list[Figure]:
        return [f for run in self.runs for f in run.figures]

    @property
    def texts(self) -> list[Text]:
        return [x for run in self.runs for x in run.texts]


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

    def decode(self, trees: object, cell: int | None = None, section: str | None = None,
               lines: Sequence[str | None] = ()) -> tuple[list[Value], list[Refusal]]:
        """The values of ``trees``, of the notebook cell ``cell`` and question ``section``;
        or, given the section of each line of a script (``lines``), each in the section of
        the line that bound it."""
        values: list[Value] = []
        refused: list[Refusal] = []
        for item in trees if isinstance(trees, list) else []:
            if not isinstance(item, dict) or "tree" not in item:
                continue  # a value the grader cannot rebuild is not an answer
            name = str(item.get("name"))[:200]
            where = section_at(lines, item.get("line")) if lines else section
            if self.count >= self.limit:
                self.first_skipped = self.first_skipped or name
                self.skipped += 1
                continue
            self.count += 1
            budget = self.codec.Budget(min(self.codec.MAX_NODES, self.nodes),
                                       whole_file=self.nodes < self.codec.MAX_NODES)
            try:
                values.append(Value(self.rel, name, self.codec.decode(item["tree"], budget),
                                    cell, where))
            except self.codec.CodecError as exc:
                refused.append(Refusal(self.rel, name, str(exc)[:300], cell, where))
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
