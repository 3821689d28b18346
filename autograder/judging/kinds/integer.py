"""An integer (a count), exactly; a float that is a whole number counts."""

from __future__ import annotations

from typing import Any

from autograder.judging.kinds.base import EntryDiff, Context, Kind, Outcome, Part, as_integer


class Integer(Kind):
    name = "integer"

    def coerce(self, value: Any, part: Part) -> Any:
        return as_integer(value)

    def wanted(self, answer: Any, part: Part) -> str:
        return "an integer"

    def same(self, got: Any, want: Any, part: Part, context: Context) -> Outcome:
        if got == want:
            return Outcome(True)
        return Outcome(False, (EntryDiff(0, 0, got, want),))

    def seal(self, seal: Any, context: str, value: Any, part: Part) -> dict:
        return {"exact": seal.digest("integer", context, int(value))}

    def same_sealed(self, got: Any, sealed: dict, seal: Any, context: str,
                    part: Part) -> Outcome:
        if seal.digest("integer", context, int(got)) == sealed["exact"]:
            return Outcome(True)
        return Outcome(False, (EntryDiff(0, 0, got, None),))


KIND = Integer()
