"""Stage 5 of grading, score: the points of each question.

A part earns its points times its verdict's credit (1 for correct, the assignment's partial
fraction for a recognised mistake, else 0); a question, the sum over its parts.
"""

from __future__ import annotations

from autograder.grading.verdicts import Judged


def score(judged: tuple[Judged, ...]) -> dict[str, float]:
    """Each question's points, by question id."""
    return {found.question.id: round(sum(part.points * verdict.credit for part, verdict in
                                         zip(found.question.parts, found.verdicts)), 6)
            for found in judged}
