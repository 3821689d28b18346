"""Week 4 (grasp metrics) as the course hands it out, through every command: its three
scripts edited in place with numpy, scipy, matplotlib and the course's WrenchUtils.py, the
internal force reassigned between the two parts, write-ups in Markdown and PDF, a notebook."""

import json
import shutil

import pytest

from assignment import bundled
from conftest import gradebook_rows, graspgrade, install_kit, kit_run

WEEK4 = bundled()["week4"]
SAMPLES = WEEK4.parent / "samples"


@pytest.fixture(scope="module")
def reports(corpus):
    """Every sample's report (revealed), from the corpus the session grades once."""
    return {path.stem: full for path, assignment, full, _ in corpus.values()
            if assignment.id == "week4"}


def found(report):
    return {q.question.id: q for q in report.questions}


def graded_question(hand_in, qid):
    """What ``grade --format json`` says of question ``qid`` of ``hand_in``."""
    report = json.loads(graspgrade("grade", "--assignment", "week4", "--format", "json",
                                   hand_in).output)
    (question,) = [q for q in report["questions"] if q["id"] == qid]
    return question


def parts(question):
    return {p.part.name: p for p in question.parts}


def test_the_course_scripts_finished_in_place_answer_each_part_in_turn(reports):
    ana = found(reports["ana"])
    assert {q: ana[q].verdict for q in ("Q1.1", "Q1.2", "Q2.2")} == dict.fromkeys(
        ("Q1.1", "Q1.2", "Q2.2"), "correct")
    q11, q12 = parts(ana["Q1.1"]), parts(ana["Q1.2"])
    # fint = 1.12 under the heading of Q1.1, 1.0 under Q1.2's, then 0.9 to try under Q1.3's
    assert q11["fint"].answer.value == pytest.approx(1.12)
    assert q12["fint"].answer.value == pytest.approx(1.0)
    assert q11["fint"].answer.source.file == "Left-Right-GraspMatrix.py"
    assert ana["Q1.1"].source_names == "fint, fxmax"   # "found: fint, fxmax in ..."
    assert reports["ana"].score == 80   # the written parts wait for a person
    assert any("WrenchUtils.py: the course's own file" in n for n in reports["ana"].notices)
    assert len(reports["ana"].figures) == 3 and not reports["ana"].errors
    drawn = reports["ana"].figures   # each part's plot under its heading
    assert [[(drawn[i].file, drawn[i].number) for i in ana[q].figures] for q in ("Q1.1", "Q1.2")
            ] == [[("Left-Right-GraspMatrix.py", 1)], [("Left-Right-GraspMatrix.py", 2)]]


def test_the_written_answers_are_read_from_the_write_up(reports):
    ana = found(reports["ana"])
    assert ana["Q1.3"].verdict == "needs-review"
    assert "about to slip" in ana["Q1.3"].parts[0].answer.value
    meaning = parts(ana["Q2.1"])["meaning"]
    assert meaning.verdict.status == "needs-review" and "force" in meaning.answer.value
    assert ana["Q2.3"].question.bonus and ana["Q2.3"].verdict == "needs-review"


def test_each_course_mistake_is_named(reports):
    ben = found(reports["ben_slips"])
    assert parts(ben["Q1.1"])["fxmax"].verdict.mistakes == ("critical-angle",)
    assert parts(ben["Q1.1"])["fint"].verdict.status == "correct"
    assert parts(ben["Q1.2"])["fint"].verdict.mistakes == ("mean-in-part-2",)
    assert parts(ben["Q2.1"])["mu"].verdict.mistakes == ("cone-half-angle",)
    frames, quality = parts(ben["Q2.2"]).values()
    assert "below the best placement's" in " ".join(frames.verdict.details)
    assert "half-angle" in " ".join(quality.verdict.details)


def test_a_placement_pointing_into_the_body_is_refused_with_its_reason(reports):
    chloe = found(reports["chloe"])
    frames = parts(chloe["Q2.2"])["frames"]
    assert frames.verdict.status == "incorrect"
    assert "finger 2's angle points into the body" in " ".join(frames.verdict.details)
    assert "trapezoid" not in chloe["Q1.3"].parts[0].answer.value  # Q2's intro ends Q1.3


def test_numbers_stated_only_in_the_write_up_go_to_a_person_quoted(reports):
    dan = found(reports["dan_prose"])
    for qid in ("Q1.1", "Q1.2"):
        assert dan[qid].verdict == "needs-review"
        assert all(p.verdict.status == "needs-review" for p in dan[qid].parts)
    assert "1.12 N" in " ".join(parts(dan["Q1.1"])["fint"].verdict.notes)


def test_a_number_stated_in_latex_is_quoted_as_written(tmp_path):
    """The quote was a repr: every backslash doubled (\\\\sqrt), and quotes in the line
    escaped."""
    (tmp_path / "writeup.md").write_text(
        "## Q1.1\n\nThe least internal force is $f_{int} = \\sqrt{5}/2 \\approx 1.118$.\n",
        encoding="utf-8")
    q11 = graded_question(tmp_path, "Q1.1")
    assert "writeup.md says “The least internal force is $f_{int} = \\sqrt{5}/2 \\approx " \
           "1.118$.”" in q11["feedback"]


def test_own_names_under_a_questions_heading_are_pointed_out_not_a_later_parts_value(tmp_path):
    """Part 1 under names of the student's own (fint_lin, fxmax_lin), fint itself only under
    Q1.2's heading and tried again under Q1.3's, and fint_lin a value off: Q1.1 has no
    answer, and says which values are named like it, not the fint of another heading."""
    text = (SAMPLES / "ana" / "Left-Right-GraspMatrix.py").read_text(encoding="utf-8")
    part1, rest = text.split("# ## Q1.2", 1)
    assert "fint = 1.12" in part1 and "fxmax = " in part1
    part1 = part1.replace("fxmax", "fxmax_lin").replace("fint = 1.12", "fint_lin = 1.3")
    (tmp_path / "Left-Right-GraspMatrix.py").write_text(
        part1.replace(", fint])", ", fint_lin])") + "# ## Q1.2" + rest, encoding="utf-8")
    shutil.copy(SAMPLES / "ana" / "WrenchUtils.py", tmp_path)
    q11 = graded_question(tmp_path, "Q1.1")
    assert q11["verdict"] == "missing"
    assert "Found fint in Left-Right-GraspMatrix.py, but under the heading of Q1.2, not of " \
        "Q1.1. Found fint_lin in Left-Right-GraspMatrix.py, named like it: if that is your " \
        "answer, name it fint." in q11["feedback"]
    assert "Found fxmax_lin in Left-Right-GraspMatrix.py" in q11["feedback"]


def test_a_right_number_under_a_name_of_ones_own_goes_to_a_person(tmp_path):
    """Part 2's largest X force named biggest_fx, unlike any answer name: it is right, so a
    person decides whether it is the answer (a number is never credited for its value
    alone); the min rule's own fint is graded as before."""
    text = (SAMPLES / "ana" / "Left-Right-GraspMatrix.py").read_text(encoding="utf-8")
    part1, rest = text.split("# ## Q1.2", 1)
    (tmp_path / "Left-Right-GraspMatrix.py").write_text(
        part1 + "# ## Q1.2" + rest.replace("fxmax", "biggest_fx"), encoding="utf-8")
    shutil.copy(SAMPLES / "ana" / "WrenchUtils.py", tmp_path)
    q12 = graded_question(tmp_path, "Q1.2")
    assert q12["verdict"] == "needs-review" and q12["score"] == 10  # fint's points
    assert "fxmax: Could not be decided automatically: biggest_fx in " \
        "Left-Right-GraspMatrix.py is right for it, but it is a name of your own, not fxmax: " \
        "a person decides whether it is your answer (name it fxmax and it is graded)." \
        in q12["feedback"]


def test_guesses_under_names_of_ones_own_earn_nothing_by_themselves(tmp_path):
    # 41 numbers of one's own under Q1.2's heading, one of them fxmax's answer: a person
    # decides, who sees the 41 (try_40 is the one named)
    guesses = [round(1.0 + 0.025 * k, 3) for k in range(41)]
    assert 2.0 in guesses
    (tmp_path / "Left-Right-GraspMatrix.py").write_text(
        "# Q1.2: the min rule\nfint = 1.0\n"
        + "".join(f"try_{k} = {g}\n" for k, g in enumerate(guesses)), encoding="utf-8")
    q12 = graded_question(tmp_path, "Q1.2")
    assert q12["verdict"] == "needs-review" and q12["score"] == 10
    assert "fxmax: Could not be decided automatically: try_40 in Left-Right-GraspMatrix.py " \
        "is right for it, one of 41 numbers under names of your own there" in q12["feedback"]


def test_a_value_tried_under_one_heading_never_answers_another_by_chance(tmp_path):
    """fint = 1.5 tried under Q1.1's heading gives an fxmax of 2.0, which is Q1.2's answer;
    Q1.2 itself is left as handed out.  Q1.2 earns nothing from Q1.1's try."""
    text = (SAMPLES / "ana" / "Left-Right-GraspMatrix.py").read_text(encoding="utf-8")
    part1, rest = text.split("# %% [markdown]\n# ## Q1.2", 1)
    tried = ("fint = 1.5\nf_all = np.array([Ginv @ np.array([-fext * np.cos(t), "
             "-fext * np.sin(t), 0, fint]) for t in thetas])\n"
             "fxmax = np.abs(f_all[:, [0, 2]]).max()\n")
    part2, part3 = rest.split("# %% [markdown]\n# ## Q1.3", 1)
    assert "fint = 1.0\n" in part2
    part2 = part2.replace("fint = 1.0\n", "fint = 0.5\n").split("fxmax = ")[0]
    (tmp_path / "Left-Right-GraspMatrix.py").write_text(
        f"{part1}{tried}\n# %% [markdown]\n# ## Q1.2{part2}", encoding="utf-8")
    shutil.copy(SAMPLES / "ana" / "WrenchUtils.py", tmp_path)
    q12 = graded_question(tmp_path, "Q1.2")
    assert q12["score"] == 0
    assert "fxmax: No answer was found" in q12["feedback"]
    assert "Found fxmax in Left-Right-GraspMatrix.py, but under the heading of Q1.1" \
        in q12["feedback"]


def test_a_sweep_of_values_under_one_heading_answers_with_its_last(tmp_path):
    # 96 guesses at fint and fxmax under Q1.1's heading, then 99: the right ones among them
    # earn nothing (each name's last value under a heading is its value there)
    guesses = [round(0.5 * 1.019 ** k, 4) for k in range(96)]
    lines = [f"fint = {g}\nfxmax = {g}" for g in guesses] + ["fint = 99.0\nfxmax = 99.0"]
    assert any(abs(g - 1.12) < 0.01 for g in guesses)
    (tmp_path / "Left-Right-GraspMatrix.py").write_text(
        "# Q1.1: the linear mapping\n" + "\n".join(lines) + "\n", encoding="utf-8")
    q11 = graded_question(tmp_path, "Q1.1")
    # 99 is graded, and earns nothing: a search's earlier values, one of them right, are no
    # answer given before an exploration, for a person to weigh
    assert q11["score"] == 0 and "fint: Not the expected answer." in q11["feedback"]
    assert q11["verdict"] == "incorrect" and "an earlier value" not in q11["feedback"]


def test_a_least_mu_only_printed_goes_to_a_person_quoted(tmp_path):
    (tmp_path / "ConvexHullUnion.py").write_text("mu = 1.01\nprint('least mu:', mu)\n",
                                                 encoding="utf-8")
    q21 = graded_question(tmp_path, "Q2.1")
    assert q21["verdict"] == "needs-review"
    assert "ConvexHullUnion.py prints “least mu: 1.01”" in q21["feedback"]


def test_a_pdf_write_up_is_read(reports):
    eve = found(reports["eve_pdf"])
    mu, meaning = parts(eve["Q2.1"]).values()
    # its script prints the least mu, kept under a name of its own: a person decides, shown
    # the name and the line
    assert mu.verdict.status == "needs-review"
    assert "mu_found in ConvexHullUnion.py is right for it, but it is a name of your own, not " \
        "leastmu; ConvexHullUnion.py prints “least mu: 1.01" in " ".join(mu.verdict.notes)
    assert "force closure" in meaning.answer.value
    assert eve["Q2.2"].verdict == "correct"


def test_a_search_in_steps_of_005_finds_the_least_mu(tmp_path):
    """Such a search stops at 1.05 (at mu = 1 the hull only touches the origin), which the
    assignment accepts as it says; within 5% it fell a hair outside."""
    hand_in = tmp_path / "coarse"
    hand_in.mkdir()
    for name in ("ConvexHullUnion.py", "WrenchUtils.py"):
        shutil.copy(SAMPLES / "ana" / name, hand_in / name)
    script = hand_in / "ConvexHullUnion.py"
    text = script.read_text(encoding="utf-8")
    assert "np.arange(0.9, 1.1, 0.01)" in text
    script.write_text(text.replace("np.arange(0.9, 1.1, 0.01)", "np.arange(0.5, 1.5, 0.05)"),
                      encoding="utf-8")
    q21 = graded_question(hand_in, "Q2.1")
    assert q21["feedback"].startswith("mu: Correct.") and q21["answer"].startswith("1.05")


def test_demo_grades_week4_samples_and_its_starters(tmp_path):
    # one sample of a script and a PDF write-up (the corpus grades every sample; demo's
    # own folder of samples is week 3's test), and the course's unmodified starters
    samples = tmp_path / "samples"
    shutil.copytree(SAMPLES / "eve_pdf", samples / "eve_pdf")
    result = graspgrade("demo", "--assignment", "week4", "--samples", samples,
                        "--out", tmp_path / "out")
    assert "Week 4: grasp metrics" in result.output
    lines = {line.split()[0]: line for line in result.output.splitlines() if line.strip()}
    assert "30/100" in lines["eve_pdf"].replace(" ", "")
    # the script computes the least wrench of the fingers it starts from itself: no points
    assert lines["unmodified_starters"].split()[1] == "0/100"
    assert (tmp_path / "out" / "eve_pdf.files" / "writeup.pdf").is_file()


def test_handout_gives_the_course_scripts_and_helper_and_its_solutions(tmp_path):
    # written only once its self-test graded these solutions (tests/authoring/test_handout.py
    # shows a wrong one refused), as scripts and as a notebook
    out = tmp_path / "handout"
    result = graspgrade("handout", "--assignment", "week4", "--out", out, "--solutions")
    assert "Left-Right-GraspMatrix.py" in result.output
    assert (out / "WrenchUtils.py").is_file()
    assert "BEGIN SOLUTION" not in (out / "ConvexHullUnion.py").read_text(encoding="utf-8")
    solutions = tmp_path / "handout-solutions"
    assert (solutions / "WrenchUtils.py").is_file()  # they run there
    assert "leastmu =" in (solutions / "ConvexHullUnion.py").read_text(encoding="utf-8")
    assert (solutions / "week4.ipynb").is_file()


def test_batch_grades_a_week4_class(tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    for name in ("dan_prose", "ben_slips"):  # two of the samples (the corpus grades each)
        shutil.copytree(SAMPLES / name, folder / name)
    graspgrade("batch", folder, "--out", tmp_path / "out", "--assignment", "week4")
    rows = gradebook_rows(tmp_path / "out")
    assert rows["dan_prose"]["status"] == "needs-review"  # its numbers are in its prose
    assert rows["dan_prose"]["Q1.1 verdict"] == "needs-review"
    assert rows["ben_slips"]["Q2.2 verdict"] == "incorrect"
    summary = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert "critical-angle" in summary


def test_gradescope_grades_a_course_hand_in(tmp_path):
    root = tmp_path / "root"
    shutil.copytree(SAMPLES / "ana", root / "submission")
    graspgrade("gradescope", "--root", root, "--assignment", "week4")
    results = json.loads((root / "results" / "results.json").read_text(encoding="utf-8"))
    visible = {t["name"].split(":")[0]: t for t in results["tests"]
               if t["visibility"] == "visible"}
    assert visible["Q2.2"]["score"] == 30 and visible["Q2.3"]["max_score"] == 0
    assert "(pending)" in visible["Q1.3"]["name"] and results["score"] == 80


def test_the_kit_installed_alone_checks_a_course_hand_in(tmp_path):
    graspgrade("kit", "--assignment", "week4", "--out", tmp_path)
    bindir = install_kit(next(tmp_path.glob("*.whl")), tmp_path / "venv")
    kit = kit_run(bindir, "check", str(SAMPLES / "ben_slips"), "--format", "json")
    assert kit.returncode == 0, kit.stderr
    shown = {q["id"]: q for q in json.loads(kit.stdout)["questions"]}
    for qid in ("Q1.1", "Q1.2", "Q2.1", "Q2.2"):  # numbers within a tolerance, a checker:
        assert "judged when you hand it in" in shown[qid]["feedback"], qid  # not in the key
        assert shown[qid]["mistakes"] == [] and shown[qid]["score"] == 0, qid
    assert shown["Q1.1"]["source"]["file"] == "Left-Right-GraspMatrix.py"  # found all the same
    # and the score line says what it does not hold yet (it said "0 / 100", no more)
    text = kit_run(bindir, "check", str(SAMPLES / "ben_slips")).stdout
    assert "Score: 0 / 100 (Q2.3 is a bonus: its points add to the score, not to the " \
           "maximum; 80 points are judged when you hand it in; 10 points wait for a person)" \
           in text


def test_reference_shows_a_written_part_as_written_with_its_rubric():
    """A written part has no reference answer: the listing says a person reads it and gives
    the rubric, rather than printing its title as if it were the answer; the JSON has null."""
    text = graspgrade("reference", "--assignment", "week4").output
    q13 = text.split("Q1.3", 1)[1].split("Q2.1", 1)[0]
    assert "(written: a person reads it; rubric: The min rule" in q13
    assert q13.count("Why the min rule is preferable") == 1  # the heading only
    rows = {row["id"]: row for row in json.loads(
        graspgrade("reference", "--assignment", "week4", "--format", "json").output)}
    assert rows["Q1.3"]["sympy"] is None and rows["Q2.1"]["parts"]["meaning"] is None
