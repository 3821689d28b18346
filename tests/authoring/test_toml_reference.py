"""docs/authoring.md's "Every key of assignment.toml" and "Every key of handout.toml": its
complete example loads, with the files it names beside it, and says what it means; it uses
every key; and every key the code takes is documented there."""

import ast
import re
import tomllib
from pathlib import Path

import pytest

from autograder.authoring import assignment as assignment_module
from autograder.authoring.assignment import (
    CHAIN,
    META,
    MISTAKE,
    NEEDS_REVIEW_POINTS,
    PART,
    QUESTION,
    RELATIONS,
    STEP,
    TOP,
    load_assignment,
)
from autograder.judging.kinds import BUILTIN

AUTHORING = Path(__file__).resolve().parents[2] / "docs" / "authoring.md"
KEYS_SECTION = "## Every key of assignment.toml"
HANDOUT_SECTION = "## Every key of handout.toml"
EXAMPLE = "### A complete example"

ANSWERS = '''\
import sympy as sp

theta1, theta2, l1, l2, d = sp.symbols("theta1 theta2 l1 l2 d")


def rotation(angle):
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


class Arm:
    """What tip() and jacobian() return."""

    def __init__(self, answer, terms=()):
        self.answer, self.terms = answer, terms

    def steps(self):
        return {"angles": [sp.Matrix([theta1, theta2])],
                "rotation": [rotation(theta1), rotation(theta1 + theta2)]}


def tip(*, swapped_links=False):
    a, b = (l2, l1) if swapped_links else (l1, l2)
    first = a * sp.Matrix([sp.cos(theta1), sp.sin(theta1)])
    second = b * sp.Matrix([sp.cos(theta1 + theta2), sp.sin(theta1 + theta2)])
    return Arm(first + second, (first, second))


def jacobian(*, swapped_links=False):
    return Arm(tip(swapped_links=swapped_links).answer.jacobian([theta1, theta2]))


def reach():
    return l1 + l2


def speed():
    return sp.sqrt(2)


def second_link():
    return d - l1


def dof():
    return 2


def ranks():
    return sp.Matrix([[2, 1]])


def to_one_one():
    return [0, sp.pi / 2]


def reaches_one_one(value, *, domains=None):
    t1, t2 = value
    x, y = sp.cos(t1) + sp.cos(t1 + t2), sp.sin(t1) + sp.sin(t1 + t2)
    if abs(sp.N(x - 1)) < 1e-9 and abs(sp.N(y - 1)) < 1e-9:
        return True, "the tip is at (1, 1)"
    return False, f"the tip is at ({sp.N(x, 4)}, {sp.N(y, 4)}), not (1, 1)"


def share():
    return sp.Rational(800, 9)
'''

PERCENT_KIND = '''\
from autograder.judging.kinds.number import Number


class Percent(Number):
    name, noun = "percent", "percentage"


KIND = Percent()
'''

HELPERS = "LINK = 1.0  # a course helper module, put beside every hand-in\n"


def doc() -> str:
    return AUTHORING.read_text(encoding="utf-8")


def section(text: str, heading: str) -> str:
    """The text under ``heading`` (a line of its own, outside fenced blocks), up to the next
    heading of its level or a higher one."""
    level = len(heading.split()[0])
    found, fenced = None, False
    for line in text.splitlines(keepends=True):
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and found is None and line.rstrip() == heading:
            found = []
            continue
        elif not fenced and found is not None and re.match(rf"#{{1,{level}}} ", line):
            break
        if found is not None:
            found.append(line)
    assert found is not None, f"docs/authoring.md has no heading {heading!r}"
    return "".join(found)


def blocks(text: str, language: str) -> list[str]:
    """The fenced blocks of ``language`` in ``text``."""
    return re.findall(rf"^```{language}[ \t]*\n(.*?)^```", text, re.MULTILINE | re.DOTALL)


def example_toml() -> str:
    found = blocks(section(section(doc(), KEYS_SECTION), EXAMPLE), "toml")
    assert len(found) == 1, f"{EXAMPLE!r} should hold one ```toml block, not {len(found)}"
    return found[0]


def example_folder(tmp_path: Path) -> Path:
    """The complete example, written as an assignment folder with the files it names."""
    folder = tmp_path / "arm"
    folder.mkdir()
    (folder / "assignment.toml").write_text(example_toml(), encoding="utf-8")
    (folder / "answers.py").write_text(ANSWERS, encoding="utf-8")
    (folder / "percent_kind.py").write_text(PERCENT_KIND, encoding="utf-8")
    for name in tomllib.loads(example_toml()).get("environment", {}).get("files", []):
        (folder / name).write_text(HELPERS, encoding="utf-8")
    return folder


def part_tables(question: dict) -> list[dict]:
    return question.get("part", [question])


@pytest.fixture
def example(tmp_path):
    folder = example_folder(tmp_path)
    return tomllib.loads(example_toml()), load_assignment(folder / "assignment.toml")


def test_the_complete_example_loads_and_says_what_it_means(example):
    data, loaded = example
    meta = data["assignment"]
    assert (loaded.id, loaded.title) == (meta["id"], meta["title"])
    assert loaded.limits.time_s == meta["time_limit"]
    assert loaded.limits.notebook_s == meta["notebook_time_limit"]
    assert loaded.limits.memory_mb == meta["memory_limit_mb"]
    assert loaded.limits.output_kb == meta["output_limit_kb"]
    assert loaded.reveal is meta["reveal"]
    assert loaded.needs_review_points == meta["needs_review_points"]
    assert loaded.aliases == {k: tuple(v) for k, v in data["aliases"].items()}

    packages = data["environment"]["packages"]
    assert loaded.environment.requirements == tuple(
        p["pip"] if isinstance(p, dict) else p for p in packages)
    assert loaded.limits.packages == tuple(
        p["module"] if isinstance(p, dict) else p for p in packages)
    assert loaded.environment.files == tuple(data["environment"]["files"])

    assert set(loaded.symbols) == set(data["symbols"])
    for name, domain in data["symbols"].items():
        got = loaded.symbols[name]
        assert got.low == (None if "min" not in domain else str(domain["min"]))
        assert got.high == (None if "max" not in domain else str(domain["max"]))
        assert got.positive is domain.get("positive", False)

    assert loaded.kinds == data["kinds"]
    assert set(loaded.mistakes) == set(data["mistakes"])
    for code, mistake in data["mistakes"].items():
        got = loaded.mistakes[code]
        assert (got.text, got.switch, got.relation) == (
            mistake["text"], mistake.get("switch"), mistake.get("relation"))
        if got.relation:
            assert loaded.relation_code(got.relation) == code
    assert "{noun}" not in loaded.sentence("sign-flipped", "matrix")

    assert [q.id for q in loaded.questions] == [q["id"] for q in data["question"]]
    assert loaded.max_score == sum(q["points"] for q in data["question"]
                                   if not q.get("bonus"))
    chains = {c["id"]: c for c in data["chain"]}
    for raw, question in zip(data["question"], loaded.questions):
        assert (question.title, question.points) == (raw["title"], raw["points"])
        assert question.file_hints == tuple(raw.get("file_hints", ()))
        assert question.output_hints == tuple(raw.get("output_hints", ()))
        assert question.bonus == raw.get("bonus", False)
        assert question.headings == tuple(raw.get("headings", ()))
        assert question.partial == raw.get("partial", {})
        assert question.specialisations == tuple(
            tuple(s.split("=")) for s in raw.get("specialisations", ()))
        if "chain" in raw:
            chain = chains[raw["chain"]]
            assert question.chain.id == chain["id"]
            assert question.chain.end == chain["end"]
            shared = {s["id"] for s in chain["step"] if s.get("per_instance") is False}
            assert {s.id for s in question.chain.steps} == {
                s["id"] if s["id"] in shared else f"{s['id']}[{i}]"
                for s in chain["step"] for i in chain["instances"]}
            for step in question.chain.steps:
                raw_step = next(s for s in chain["step"] if s["id"] == step.key)
                assert step.transpose is raw_step.get("transpose", False)
                assert step.defines is raw_step.get("defines", False)
                assert (step.instance is None) == (step.key in shared)
                if "step_suffix" in raw and step.names:
                    assert step.names[0].endswith(raw["step_suffix"])
        else:
            assert question.chain is None
        assert len(question.parts) == len(part_tables(raw))
        for table, part in zip(part_tables(raw), question.parts):
            kind = table.get("kind", "matrix")
            assert (part.kind, part.answer_kind.name) == (kind, kind)
            assert part.name == table.get("name", "answer")
            components = tuple(table.get("components", ()))
            joined = (", ".join(components),) if components else ()
            assert part.names == tuple(table.get("names", ())) + joined
            assert part.components == components
            assert part.prose == table.get("prose", False)
            assert part.reference == table.get("reference", "")
            fields = part.answer_kind.fields
            assert set(part.options) == set(fields)
            for key in fields:
                if key in table:
                    assert part.options[key] == table[key]
        assert sum(p.points for p in question.parts) == question.points

    written = next(p for q in loaded.questions for p in q.parts if p.kind == "written")
    assert written.reference == "" and written.names == ()
    own = next(p for q in loaded.questions for p in q.parts if p.kind in data["kinds"])
    assert own.answer_kind.name == own.kind

    late = data["late"]
    assert loaded.late.due == late["due"]
    assert (loaded.late.per_day, loaded.late.flagged, loaded.late.cap) == (
        late["per_day"], late["flagged"], late["max"])


def test_the_complete_example_uses_every_key_and_kind():
    data = tomllib.loads(example_toml())
    questions = data["question"]
    parts = [p for q in questions for p in part_tables(q)]
    used = {
        "the top level": (set(TOP), set(data)),
        "[assignment]": (set(META), set(data["assignment"])),
        "[[chain]]": (set(CHAIN), {k for c in data["chain"] for k in c}),
        "[[chain.step]]": (set(STEP), {k for c in data["chain"] for s in c["step"] for k in s}),
        "[[question]]": (set(QUESTION) - set(PART), {k for q in questions for k in q}),
        "a part": (set(PART), {k for p in parts for k in p}),
        "[mistakes.CODE]": (set(MISTAKE), {k for m in data["mistakes"].values() for k in m}),
        "the kinds' fields": ({f for k in BUILTIN.values() for f in k.fields},
                              {k for p in parts for k in p}),
        "the kinds": ({*BUILTIN, *data["kinds"]}, {p.get("kind", "matrix") for p in parts}),
        "the relations": (set(RELATIONS),
                          {m.get("relation") for m in data["mistakes"].values()}),
        "[environment]": ({"packages", "files"}, set(data["environment"])),
        "a package table": ({"pip", "module"}, {k for p in data["environment"]["packages"]
                                                if isinstance(p, dict) for k in p}),
        "[symbols]": ({"min", "max", "positive"}, {k for s in data["symbols"].values()
                                                   for k in s}),
        "[late]": ({"due", "per_day", "flagged", "max"}, set(data["late"])),
    }
    for where, (keys, found) in used.items():
        assert keys <= found, f"the complete example leaves out {sorted(keys - found)} of {where}"
    assert any(isinstance(p, str) for p in data["environment"]["packages"])
    assert "part" in {k for q in questions for k in q} and any("part" not in q for q in questions)


def test_the_complete_examples_references_compute_answers_of_their_kinds(example):
    from autograder.authoring.catalogue import build_cache

    _, loaded = example
    built = build_cache(loaded)  # each answer of its part's kind; the checker passes its own
    assert set(built["answers"]) == {f"{q.id}/{p.name}" for q in loaded.questions
                                     for p in q.parts}
    assert built["warnings"] == []  # every switch changes an answer
    assert built["catalog"]["Q1/answer"], "swapped-links and one-link give Q1 wrong answers"


def parser_keys() -> set[str]:
    """The keys the loader's own tables take that are written in its code, not in a tuple
    of their own: those of ``_known(table, (...), where)`` calls, and the set ``_late``
    checks ``[late]`` with."""
    tree = ast.parse(Path(assignment_module.__file__).read_text(encoding="utf-8"))
    keys = set()

    def strings(node):
        return {e.value for e in getattr(node, "elts", ())
                if isinstance(e, ast.Constant) and isinstance(e.value, str)}

    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "_known" \
                and len(node.args) > 1:
            keys |= strings(node.args[1])
        if isinstance(node, ast.FunctionDef) and node.name == "_late":
            keys |= {k for sub in ast.walk(node) if isinstance(sub, ast.Set)
                     for k in strings(sub)}
    return keys


def test_every_key_the_code_takes_is_documented():
    from autograder.authoring.masters import SPEC_KEYS

    text = re.sub(r"^```.*?^```", "", doc(), flags=re.MULTILINE | re.DOTALL)
    spans = set(re.findall(r"`([^`]+)`", text))
    wanted = {
        "the top level": TOP, "[assignment]": META, "[[chain]]": CHAIN,
        "[[chain.step]]": STEP, "a part": PART, "[[question]]": QUESTION,
        "[mistakes.CODE]": MISTAKE,
        "the kinds' fields": tuple(f for k in BUILTIN.values() for f in k.fields),
        "the kinds": tuple(BUILTIN), "the relations": tuple(RELATIONS),
        "needs_review_points": tuple(f'"{v}"' for v in NEEDS_REVIEW_POINTS),
        "the other tables": tuple(parser_keys() | {"packages", "files", "pip", "module", "min",
                                                   "max", "positive", "due", "per_day",
                                                   "flagged"}),
        "handout.toml": tuple(SPEC_KEYS), "[expect]": ("scripts", "starter"),
    }
    for where, keys in wanted.items():
        missing = sorted(k for k in keys if k not in spans)
        assert not missing, (f"docs/authoring.md documents no `{'`, `'.join(missing)}` of "
                             f"{where}: add it to '{KEYS_SECTION}'")


def test_the_handout_example_is_a_handout_of_the_complete_example(tmp_path):
    from autograder.authoring.masters import load_spec, percent_cells, resolve

    text = section(doc(), HANDOUT_SECTION)
    [toml], [master] = blocks(text, "toml"), blocks(text, "python")
    (tmp_path / "handout.toml").write_text(toml, encoding="utf-8")
    data = tomllib.loads(toml)
    for name in {*data["scripts"], *data["notebook_parts"]}:
        (tmp_path / name).write_text(master, encoding="utf-8")
    spec = load_spec(tmp_path)

    arm = tomllib.loads(example_toml())
    assert set(spec.texts) == {q["id"] for q in arm["question"]}
    assert set(spec.script_questions) <= set(spec.texts)
    assert {c for codes in spec.starter_mistakes.values() for c in codes} <= set(arm["mistakes"])
    assert [name for name, _ in spec.files] == list(spec.scripts)

    starter, solution = resolve(master, "starter", "m"), resolve(master, "solution", "m")
    assert "BEGIN" not in starter + solution and "END" not in starter + solution
    assert "first link only" in starter and "first link only" not in solution
    assert "theta1 + theta2" in solution and "theta1 + theta2" not in starter
    compile(starter, "starter", "exec"), compile(solution, "solution", "exec")
    assert [kind for kind, _ in percent_cells(solution)] == ["markdown", "code"]
