"""Hand-ins made the way students really work: the course's Kb_left-finger.py and
Kj_left-finger.py edited in place, copied per question, pasted into one notebook.

Each fixture under tests/fixtures/course/ is one hand-in; its README line is the comment
above its test.  The verdicts are what a careful TA would give.
"""

import pytest

from autograder.grading.pipeline import grade
from conftest import FIXTURES, SAMPLES

COURSE = FIXTURES / "course"
REPORTS: dict = {}
"""The course hand-ins' revealed reports, by name: the run's shared corpus graded them."""


@pytest.fixture(scope="module", autouse=True)
def _graded_once(corpus):
    REPORTS.update({path.name: full.to_json() for path, _, full, _ in corpus.values()
                    if path.parent == COURSE})


def graded(name: str) -> dict:
    report = REPORTS[name]
    return {q["id"]: q for q in report["questions"]} | {"errors": report["errors"]}


def verdicts(name: str) -> dict[str, str]:
    return {qid: q["verdict"] for qid, q in graded(name).items() if qid != "errors"}


# The Kb script with the right finger added, nothing else: Q1 only.  The right finger's own
# term Kb2 is an intermediate, not an attempt at Q2.
def test_a_hand_in_answering_only_q1_is_not_marked_wrong_on_q2():
    assert verdicts("q1_only") == {"Q1": "correct", "Q2": "missing", "Q3": "missing",
                                   "Q4": "missing", "Q4r": "missing", "Q5": "missing"}


# Kb script edited in place for Q2 (Kbtotal is now the soft-finger stiffness), Kj script edited
# in place for Q4 (Kj is the rolling Kj); the radius is only printed.
def test_answers_overwritten_in_place_answer_the_question_they_solve():
    q = graded("edited_in_place")
    assert (q["Q2"]["verdict"], q["Q2"]["source"]["name"]) == ("correct", "Kbtotal")
    assert (q["Q4"]["verdict"], q["Q4"]["source"]["name"]) == ("correct", "Kj")
    assert q["Q1"]["verdict"] == q["Q3"]["verdict"] == "missing"
    assert "Kbtotal in Kb_left-finger.py is the answer to Q2, not to Q1" in q["Q1"]["feedback"]
    assert "Kj in Kj_left-finger.py is the answer to Q4, not to Q3" in q["Q3"]["feedback"]


def test_an_answer_only_printed_goes_to_a_person_quoting_the_line():
    for name in ("edited_in_place", "radius_printed"):
        q4r = graded(name)["Q4r"]
        assert q4r["verdict"] == "needs-review" and q4r["score"] == 0
        assert "prints “critical radius: r = " in q4r["feedback"]


# Q1 in the Kb script, Q2 in a copy of it with kq typed for the joint springs.
def test_kq_for_the_joint_springs_is_named_on_the_total_not_on_one_finger():
    q2 = graded("kq_for_joints")["Q2"]
    assert (q2["source"]["file"], q2["source"]["name"]) == ("Kb_soft-finger.py", "Kbtotal")
    assert q2["mistakes"] == ["symbol-substitution"]
    assert q2["first_wrong_step"]["name"] == "Cf1"
    assert graded("kq_for_joints")["Q1"]["verdict"] == "correct"


@pytest.mark.parametrize("name", ["complete", "one_file_per_question", "pasted_notebook"])
def test_complete_hand_ins_in_the_course_style_score_every_question(name):
    got = verdicts(name)
    assert [got[q] for q in ("Q1", "Q2", "Q3", "Q4")] == ["correct"] * 4
    assert got["Q4r"] == ("needs-review" if name == "one_file_per_question" else "correct")


def test_a_name_reused_cell_after_cell_answers_each_question_with_its_own_value():
    q = graded("pasted_notebook")
    assert (q["Q1"]["source"]["name"], q["Q1"]["source"]["cell"]) == ("Kbtotal", 1)
    assert (q["Q2"]["source"]["name"], q["Q2"]["source"]["cell"]) == ("Kbtotal", 2)
    assert (q["Q3"]["source"]["name"], q["Q4"]["source"]["name"]) == ("Kj", "KjQ4")


# (fixture, question, first wrong step's variable, its entries, a mistake code it must carry)
FIRST_WRONG = [
    ("jq2_sign_slip", "Q1", "Jq2", [[3, 2]], None),
    ("jacobian_slip_own_names", "Q1", "Jright", [[1, 2]], None),
    ("jb2t_slip", "Q1", "Jb2t", None, None),
    ("kfp_not_inverted", "Q1", "Kfp2", None, None),
    ("hmat_kept_3x6", "Q2", "Hmat", [], "hard-contact-H"),
    ("ctip_on_forces", "Q2", "Cf1", None, None),
    ("rolling_sign", "Q4", "dJtran1pQ4", None, "rolling-sign"),
]


@pytest.mark.parametrize("name, qid, variable, entries, code", FIRST_WRONG,
                         ids=[f[0] for f in FIRST_WRONG])
def test_a_wrong_answer_names_its_first_wrong_step(name, qid, variable, entries, code):
    q = graded(name)[qid]
    step = q["first_wrong_step"]
    assert q["verdict"] == "incorrect" and step["name"] == variable
    assert step["file"].endswith(".py") and step["cell"] is None
    if entries is not None:
        assert step["entries"] == entries
    assert (code in q["mistakes"]) if code else True
    assert f"The first wrong step is your {variable} (" in q["feedback"]


def test_a_wrong_shape_of_step_says_which_shape_belongs():
    step = graded("hmat_kept_3x6")["Q2"]["first_wrong_step"]
    assert step["problem"] == "is a 3x6 matrix, where a 4x6 matrix belongs"


def test_the_first_wrong_step_shows_the_students_entries_and_reveals_the_reference_only_to_staff(
        assignment):
    step = graded("jq2_sign_slip")["Q1"]["first_wrong_step"]
    assert step["got"] == ["link"] and step["expected"] == ["-link"]
    report = grade(COURSE / "jq2_sign_slip", assignment, reveal=False).to_json()
    assert report["questions"][0]["first_wrong_step"]["expected"] is None


def test_every_step_right_and_the_answer_wrong_says_where_the_chain_breaks():
    q1 = graded("sum_wrong")["Q1"]
    assert q1["first_wrong_step"] is None
    assert "Your Kb1 and Kb2 are right; Kbtotal is not their sum." in q1["feedback"]


# A sign slip at (1,3) of the right finger's Jacobian changes neither Kb.
def test_a_wrong_step_that_leaves_the_answer_right_costs_nothing_but_is_said():
    q1 = graded("harmless_slip")["Q1"]
    assert (q1["verdict"], q1["score"]) == ("correct", 20)
    assert "Your Jq2 (the right finger's Jacobian) differs at (1,3), but that does not " \
           "change Q1's answer" in q1["feedback"]


# Kb_soft.py computes Q2 with its own 4x6 H4, beside the course's Kb script and its 3x6
# Hmat: a step is looked for in the answer's own file first, and never in a file meant for
# another question, so Q1's H is not taken for a wrong H of Q2.
def test_a_step_of_another_questions_file_is_not_blamed():
    q2 = graded("soft_file_own_h")["Q2"]
    assert q2["verdict"] == "correct" and "does not change" not in q2["feedback"]


def test_a_step_is_taken_by_the_name_that_fits_its_shape():
    from autograder.authoring.assignment import load_assignment

    report = grade(SAMPLES / "alice", load_assignment()).to_json()
    assert all(q["verdict"] == "correct" and "does not change" not in q["feedback"]
               for q in report["questions"])  # H is Q1's; Q2's is H_soft


# The (3,2) slip changes Kb but not Kj: Q3 and Q4 stay right, and say so.
def test_the_same_slip_is_wrong_for_kb_and_harmless_for_kj():
    q = graded("jq2_sign_slip")
    assert q["Q1"]["verdict"] == "incorrect"
    assert q["Q3"]["verdict"] == q["Q4"]["verdict"] == "correct"
    assert "Your Jq2" in q["Q3"]["feedback"]


# One Kb script: Q1, then the Q2 changes below it, reassigning Kbtotal and its steps.
def test_each_value_a_script_reassigns_is_a_candidate_of_its_own():
    q = graded("reassigned_in_one_script")
    assert q["Q1"]["verdict"] == q["Q2"]["verdict"] == "correct"
    assert q["Q1"]["source"]["name"] == q["Q2"]["source"]["name"] == "Kbtotal"


# A harmless slip in Jq2 (a row the contact does not transmit) beside the real bug, Kfp1 not
# inverted: the real bug is the first wrong step, not the slip that changed nothing.
def test_a_slip_that_changes_nothing_is_not_blamed_for_the_real_bug():
    step = graded("harmless_slip_and_real_bug")["Q1"]["first_wrong_step"]
    assert step["name"] == "Kfp1"


def test_a_harmless_slip_does_not_hide_a_wrong_sum():
    q1 = graded("harmless_slip_and_wrong_sum")["Q1"]
    assert q1["first_wrong_step"] is None
    assert "Your Kb1 and Kb2 are right; Kbtotal is not their sum." in q1["feedback"]


# The reassigned script again, its body under `if __name__ == "__main__":`, as many are.
def test_values_reassigned_inside_a_main_guard_are_candidates_too(tmp_path):
    from autograder.authoring.assignment import load_assignment

    source = (COURSE / "reassigned_in_one_script" / "Kb_left-finger.py").read_text()
    body = "\n".join("    " + line for line in source.splitlines())
    (tmp_path / "Kb_left-finger.py").write_text("if __name__ == '__main__':\n" + body + "\n")
    report = grade(tmp_path, load_assignment()).to_json()
    assert [q["verdict"] for q in report["questions"][:2]] == ["correct", "correct"]
