"""assignment.toml is loaded into dataclasses, and a broken file gets a clear message."""

from pathlib import Path

import pytest

from autograder.authoring.assignment import AssignmentError, load_assignment

GOOD_QUESTION = '''
[[question]]
id = "Q1"
title = "Kb"
points = 10
reference = "reference.grasp.example2:q1_direct_stiffness"
names = ["Kb"]
'''


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "assignment.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_bundled_assignment_has_the_six_questions(assignment):
    assert [q.id for q in assignment.questions] == ["Q1", "Q2", "Q3", "Q4", "Q4r", "Q5"]
    assert assignment.question("Q2").specialisations == (
        ("link", "1"), ("kb", "ka"), ("kc", "ka"))
    assert [p.name for p in assignment.question("Q5").parts] == ["table", "min_fingers"]
    assert "Kbtotal" in assignment.question("Q1").parts[0].names
    assert assignment.limits.time_s == 60 and assignment.limits.memory_mb == 2048
    assert assignment.max_score == 100


@pytest.mark.parametrize("text, message", [
    ("[[question]\nid=", "not valid TOML"),
    ("[assignment]\nid='x'\n", "no \\[\\[question\\]\\] tables"),
    (GOOD_QUESTION.replace('points = 10', 'points = "ten"'), "'points' must be int or float"),
    (GOOD_QUESTION.replace('names = ["Kb"]', 'names = []'), "at least one answer name"),
    (GOOD_QUESTION.replace('reference = "reference.grasp.example2:q1_direct_stiffness"',
                           'reference = "q1"'), "must look like 'module:function'"),
    (GOOD_QUESTION + '\nkind = "poem"\n', "kind 'poem' is not one of"),
    (GOOD_QUESTION + GOOD_QUESTION, "question ids repeat"),
    (GOOD_QUESTION + 'partial = { typo = 0.5 }\n', "unknown mistake code 'typo'"),
    (GOOD_QUESTION + 'specialisations = ["link"]\n', "must look like 'symbol=value'"),
    ('[aliases]\nw = ["r"]\n' + GOOD_QUESTION, "must include 'w' itself"),
    (GOOD_QUESTION + 'partail = { scaled = 0.5 }\n',
     "question 1: unknown key 'partail'; did you mean 'partial'\\?"),
    (GOOD_QUESTION + 'tolerance = 0.01\n', "question Q1: 'tolerance' applies to kind 'number'"),
    (GOOD_QUESTION + 'kind = "equation"\n', "an equation needs 'unknown'"),
    (GOOD_QUESTION + 'kind = "vectr"\n', "did you mean 'vector'\\?"),
    (GOOD_QUESTION + 'kind = "number"\ntolerance = 2\n', "relative tolerance in \\[0, 1\\)"),
    (GOOD_QUESTION + 'checker = "reference.grasp.example2:w"\n',
     "'checker' applies to kind 'checked' only"),
    (GOOD_QUESTION + 'kind = "checked"\n', "question Q1: missing 'checker'"),
    (GOOD_QUESTION + 'kit = "maybe"\n', "'kit' must be \"check\" or \"hidden\""),
    (GOOD_QUESTION + 'kit = "hidden"\n', "kit = \"hidden\" is for answers that are not "
                                          "symbolic"),
    (GOOD_QUESTION + 'kind = "checked"\nchecker = "reference.rolling.questions:traces_circle"'
                     '\nkit = "check"\n', "a checked part is judged at hand-in"),
    ('[mistakes]\ntypo = "A typo."\n' + GOOD_QUESTION, "must be a table with 'text'"),
    ('[mistakes.typo]\ntext = "A typo."\n' + GOOD_QUESTION, "say how it is recognised"),
    ('[mistakes.typo]\ntext = "A typo."\nrelation = "negatd"\n' + GOOD_QUESTION,
     "did you mean 'negated'\\?"),
    ('[mistakes.typo]\ntext = "A typo."\nswich = "typo"\n' + GOOD_QUESTION,
     "\\[mistakes.typo\\]: unknown key 'swich'; did you mean 'switch'\\?"),
    ('[mistakes.a]\ntext = "A."\nrelation = "negated"\n[mistakes.b]\ntext = "B."\n'
     'relation = "negated"\n' + GOOD_QUESTION, "a and b both declare relation 'negated'"),
    ('[assignment]\ntime_limt = 3\n' + GOOD_QUESTION,
     "\\[assignment\\]: unknown key 'time_limt'; did you mean 'time_limit'"),
    ('[[questions]]\nid = "Q1"\n' + GOOD_QUESTION, "unknown key 'questions'; did you mean"),
    (GOOD_QUESTION + 'chain = "c"\n[[chain]]\nid = "c"\n[[chain.step]]\nid = "J"\n'
     'what = "J"\nnames = ["J"]\ntranspsoe = true\n',
     "chain c step 1: unknown key 'transpsoe'; did you mean 'transpose'"),
])
def test_broken_assignment_files_are_refused_with_the_reason(tmp_path, text, message):
    with pytest.raises(AssignmentError, match=message):
        load_assignment(write(tmp_path, text))


def test_parts_must_add_up_to_the_question_points(tmp_path):
    text = GOOD_QUESTION.replace('reference = "reference.grasp.example2:q1_direct_stiffness"\n'
                                 'names = ["Kb"]\n', '') + '''
  [[question.part]]
  name = "a"
  points = 4
  reference = "reference.grasp.example2:q1_direct_stiffness"
  names = ["a"]
'''
    with pytest.raises(AssignmentError, match="add up to 4.0, not 10.0"):
        load_assignment(write(tmp_path, text))


def test_unreadable_file_is_reported(tmp_path):
    with pytest.raises(AssignmentError, match="cannot read"):
        load_assignment(tmp_path / "missing.toml")


CHAIN = '''
[[chain]]
id = "direct"
instances = ["left", "right"]

  [[chain.step]]
  id = "jacobian"
  what = "the {instance} finger's Jacobian"
  names = ["Jq{n}", "J_{instance}"]

  [[chain.step]]
  id = "H"
  what = "the contact model"
  names = ["Hmat"]
  per_instance = false
'''


def test_a_chain_expands_its_steps_once_per_instance(tmp_path):
    loaded = load_assignment(write(tmp_path, CHAIN + GOOD_QUESTION + 'chain = "direct"\n'
                                   'step_suffix = "Q4"\n'))
    steps = loaded.question("Q1").chain.steps
    assert [s.id for s in steps] == ["jacobian[left]", "jacobian[right]", "H"]
    assert steps[1].what == "the right finger's Jacobian"
    assert steps[1].names == ("Jq2Q4", "J_rightQ4", "Jq2", "J_right")
    assert steps[1].index == 1 and steps[2].index == 0
    assert "Jq1" in loaded.step_names


@pytest.mark.parametrize("text, message", [
    (CHAIN + GOOD_QUESTION + 'chain = "geometric"\n', "chain 'geometric' is not one of"),
    (CHAIN.replace("{instance} finger", "{side} finger") + GOOD_QUESTION,
     "bad placeholder in a name or 'what'"),
    (CHAIN + GOOD_QUESTION.replace('names = ["Kb"]', 'names = ["Kb", "Jq2"]')
     + 'chain = "direct"\n', "Jq2 name a step of a chain, and a step is never an answer"),
])
def test_broken_chains_are_refused_with_the_reason(tmp_path, text, message):
    with pytest.raises(AssignmentError, match=message):
        load_assignment(write(tmp_path, text))


def test_the_bundled_chains_name_the_course_scripts_intermediates(assignment):
    names = assignment.step_names.keys()
    assert {"Jq1", "Jq2", "Jb1t", "Jb2t", "Hmat", "Kfp1", "Kp2", "Kb1", "Kb2", "bctwist1",
            "ctwist2", "djoints1", "ftwist2", "diff1", "dJtran2p", "dfbody1",
            "dJtran1pQ4"} <= names
    assert not names & set(assignment.question("Q2").parts[0].names)
