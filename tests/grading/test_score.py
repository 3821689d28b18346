"""Scoring (autograder/grading/score.py): a part earns its points times its credit, a
question the sum of its parts."""

from autograder.authoring.assignment import Part, Question
from autograder.grading.score import score
from autograder.grading.verdicts import Judged
from autograder.judging.judge import Verdict


def question(qid, *points):
    parts = tuple(Part(f"p{i}", "", p, "answers.py:f", "matrix", ("x",))
                  for i, p in enumerate(points))
    return Question(qid, qid, sum(points), parts)


def judged(q, *credits):
    verdicts = tuple(Verdict(q.id, p.name, "correct" if c == 1 else "incorrect", c)
                     for p, c in zip(q.parts, credits))
    return Judged(q, verdicts, (), "partial")


def test_points_are_each_parts_points_times_its_credit():
    q1, q2 = question("Q1", 3, 2), question("Q2", 10)
    assert score((judged(q1, 1.0, 0.25), judged(q2, 0.0))) == {"Q1": 3.5, "Q2": 0.0}


def test_points_are_rounded_so_that_thirds_add_up():
    q = question("Q", 1, 1, 1)
    assert score((judged(q, 1 / 3, 1 / 3, 1 / 3),)) == {"Q": 1.0}
