"""An answer the assignment's own checker judges (there may be many right ones: any motion
that makes the contact trace a circle).  The value is read as numbers: a vector or a matrix,
a lone number as 1x1.

Field: ``checker``, ``"module:function"`` beside the toml.  The function receives the
coerced value (a sympy matrix of numbers) and returns ``(accepted, sentence)``; the sentence
is shown either way.  The reference's own answer must pass it.  The kit carries no checker:
such an answer is judged when it is handed in.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from autograder.judging.kinds.base import (
    Functions,
    Kind,
    Outcome,
    Part,
    as_matrix,
    as_number,
    item,
    same_shape,
)
from autograder.judging.kinds.vector import KIND as VECTOR
from autograder.judging.lazy import sympy as sp


class Checked(Kind):
    name, fields, functions = "checked", ("checker",), ("checker",)

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        return {"checker": function("checker")}

    def coerce(self, value: Any, part: Part) -> Any:
        got = VECTOR.coerce(value, part) or as_matrix(value)
        if got is None:
            lone = as_number(value)
            got = None if lone is None else sp.ImmutableMatrix([[lone]])
        if got is None or not all(as_number(e) is not None for e in got):
            return None
        return got

    def wanted(self, answer: Any, part: Part) -> str:
        count = len(answer) if isinstance(answer, sp.MatrixBase) else 1
        return "a number" if count == 1 else f"{count} numbers (a list or a matrix)"

    shape = staticmethod(same_shape)
    place = staticmethod(item)

    def same(self, got: Any, want: Any, part: Part, functions: Functions) -> Outcome:
        accepted, reason = functions("checker")(got)
        return Outcome(bool(accepted), details=(str(reason),) if reason else ())

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> None:
        return None  # the checker is reference code: the kit cannot judge it

    def check_example(self, answer: Any, part: Part, functions: Functions) -> str | None:
        accepted, reason = functions("checker")(answer)
        return None if accepted else f"its example answer fails the checker " \
                                     f"{part.options['checker']!r}: {reason}"


KIND = Checked()
