"""An answer the assignment's own checker judges: there may be many right ones (any motion
that makes the contact trace a circle), or it is judged together with other parts of its
question (a placement with the quality it claims).

Field: ``checker``, ``"module:function"`` beside the toml.  It is called as

    checker(value, *, parts=..., domains=..., answer=...)

where ``value`` is the student's answer read as numbers: a sympy Matrix (a vector as a
column, a lone number as 1x1); ``parts``, if the function takes it, maps the names of the
question's other parts to the values bound to them, each in its kind's form (a number part:
a sympy number; a matrix part: a sympy Matrix), or is missing a part the hand-in has no
value for; ``domains``, if it takes it, maps symbol names to their declared domains
(:class:`autograder.judging.compare.Domain`: ``low``, ``high``, ``positive``); and
``answer``, if it takes it, is the reference's own answer, read as numbers like ``value``
(the best placement a search found, to measure a student's against).  It returns
``(accepted, sentence)``: True, False, or None for "a person must decide", and the sentence
to show either way.  The reference's own answer (a list, a number or a matrix) must pass
it, with the other parts' reference answers.  The kit carries no checker: such an answer
is judged when it is handed in.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import Any

from autograder.judging.kinds.base import (Context, Kind, Outcome, Part, as_matrix, as_number,
                                           item, same_shape)
from autograder.judging.kinds.vector import KIND as VECTOR
from autograder.judging.lazy import sympy as sp


def _numbers(value: Any) -> Any:
    """A value as numbers: a vector (as a column), a matrix, or a lone number as 1x1."""
    got = VECTOR.coerce(value, None)
    got = got if got is not None else as_matrix(value)
    if got is None:
        lone = as_number(value)
        got = None if lone is None else sp.ImmutableMatrix([[lone]])
    if got is None or not all(as_number(e) is not None for e in got):
        return None
    return got


def _called(checker: Callable[..., Any], value: Any, answer: Any, context: Context) -> Outcome:
    """The checker's verdict on ``value``, given what of the context (and the reference's
    ``answer``) it asks for."""
    takes = inspect.signature(checker).parameters
    extra = {name: getattr(context, name) for name in ("parts", "domains") if name in takes}
    if "answer" in takes:
        extra["answer"] = answer
    accepted, reason = checker(value, **extra)
    correct = None if accepted is None else bool(accepted)
    return Outcome(correct, details=(str(reason),) if reason else ())


class Checked(Kind):
    name, fields, functions, joint = "checked", ("checker",), ("checker",), True
    sealable = False
    refused = "Not accepted"  # there are many right answers, not one expected

    def options(self, table: Mapping[str, Any], function: Callable[[str], str]
                ) -> dict[str, Any]:
        return {"checker": function("checker")}

    def coerce(self, value: Any, part: Part) -> Any:
        return _numbers(value)

    def wanted(self, answer: Any, part: Part) -> str:
        numbers = _numbers(answer)
        count = len(numbers) if numbers is not None else 1
        return "a number" if count == 1 else f"{count} numbers (a list or a matrix)"

    def shape(self, got: Any, answer: Any) -> str | None:
        want = _numbers(answer)
        return None if want is None else same_shape(got, want)

    place = staticmethod(item)

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        return _called(context.function("checker"), got, want, context)

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> None:
        return None  # the checker is reference code: the kit cannot judge it

    def check_example(self, answer: Any, part: Part, context: Context) -> str | None:
        found = _called(context.function("checker"), answer, answer, context)
        if found.correct:
            return None
        return (f"its example answer fails the checker {part.options['checker']!r}: "
                f"{' '.join(found.details)}")


KIND = Checked()
