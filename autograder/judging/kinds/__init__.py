"""The kinds of answer an assignment can ask for: one module each, holding all of the kind
(see :mod:`autograder.judging.kinds.base` for what that is).

The built-in kinds are the modules here: ``matrix``, ``vector``, ``expression``,
``equation``, ``number``, ``integer``, ``table``, ``checked`` and ``written``.  An assignment may add its
own from a module beside its toml (``[kinds] NAME = "file.py"``), defining ``KIND`` as this
package's modules do; adding a kind touches no other file.  A part names its kind in the
toml, and a name no kind has is an error, never a fallthrough.
"""

from __future__ import annotations

from typing import Any

from autograder.judging.kinds import (
    checked,
    equation,
    expression,
    integer,
    matrix,
    number,
    table,
    vector,
    written,
)
from autograder.judging.kinds.base import (
    Context,
    EntryDiff,
    Kind,
    KindError,
    Outcome,
    as_compared,
    as_matrix,
    shape_words,
)

BUILTIN: dict[str, Kind] = {module.KIND.name: module.KIND for module in (
    matrix, vector, expression, equation, number, integer, table, checked, written)}
"""The kinds every assignment may name, by name."""

__all__ = ["BUILTIN", "Context", "EntryDiff", "Kind", "KindError", "Outcome", "as_compared",
           "as_matrix", "coerce", "kind_of_module", "shape_words"]


def coerce(part: Any, value: Any) -> Any:
    """The student's value in the form ``part``'s kind compares, or None; text is parsed as
    an expression first."""
    if isinstance(value, str) and not part.answer_kind.textual:
        # (here, not at the top: the codec imports sympy, 0.3 s that loading an assignment
        # must not spend before the sandbox's children have started)
        from autograder.sandbox.inside.codec import CodecError, parse_text

        try:
            value = parse_text(value)
        except CodecError:
            return None
    return part.answer_kind.coerce(value, part)


def kind_of_module(module: Any, name: str) -> Kind:
    """The kind an assignment's own ``module`` defines as ``KIND``, checked to be one and to
    go by ``name``; raises KindError saying what is wrong."""
    found = getattr(module, "KIND", None)
    if not isinstance(found, Kind):
        raise KindError("it defines no KIND, an instance of a subclass of "
                        "autograder.judging.kinds.base.Kind")
    if found.name != name:
        raise KindError(f"its KIND is named {found.name!r}, not {name!r}")
    return found
