"""The grader's layout, read from its source: no circle of imports, and one way into the
sandbox.

Every import counts, at the top of a module, inside a function or under ``TYPE_CHECKING``:
a circle that only a lazy import keeps from failing is a circle all the same.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SANDBOX = "autograder.sandbox"
CODEC = "autograder.sandbox.inside.codec"
"""The format values cross the sandbox's wall in: both sides speak it, so the grader's
stages may import it directly (importing it through the package would import sympy before
any child has started)."""
KNOWN_CIRCLES: list[set[str]] = []
"""Circles left for a change of their own: a new one fails, and so does a listed one once it
is gone."""


def modules(folder: str) -> dict[str, Path]:
    """The modules under ``folder`` of the checkout, by dotted name."""
    found = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that module ``name`` (at ``path``) imports: ``from a import
    b`` imports ``a.b`` when that is a module, else ``a``."""
    found = set()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # (the grader's own imports are absolute; relative ones count too)
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            found |= {f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                      for a in node.names}
    return {module for module in found if module in known and module != name}


def circles(graph: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found = []

    def visit(module: str) -> None:
        index[module] = low[module] = len(index)
        stack.append(module)
        for other in sorted(graph[module]):
            if other not in index:
                visit(other)
                low[module] = min(low[module], low[other])
            elif other in stack:
                low[module] = min(low[module], index[other])
        if low[module] == index[module]:
            component = set()
            while module not in component:
                component.add(stack.pop())
            if len(component) > 1:
                found.append(component)

    for module in sorted(graph):
        if module not in index:
            visit(module)
    return found


def in_sandbox(name: str) -> bool:
    return name == SANDBOX or name.startswith(SANDBOX + ".")


def test_the_graders_imports_make_no_circle():
    known = modules("autograder")
    graph = {name: imports(name, path, set(known)) for name, path in known.items()}
    found = sorted(map(sorted, circles(graph)))
    assert found == sorted(map(sorted, KNOWN_CIRCLES)), f"circles of imports: {found}"


def test_lazy_and_type_checking_imports_count(tmp_path):
    (tmp_path / "c.py").write_text("from typing import TYPE_CHECKING\n"
                                   "if TYPE_CHECKING:\n    from p.a import A\n"
                                   "def f():\n    from p import b\n    import p.d\n")
    assert imports("p.c", tmp_path / "c.py", {"p", "p.a", "p.b", "p.c"}) == {"p.a", "p.b"}
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [{"a", "b", "c"}]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_sandbox_is_entered_only_through_its_package():
    known = {**modules("autograder"), **modules("benchmarks")}
    inner = {name for name in known if in_sandbox(name) and name not in (SANDBOX, CODEC)}
    assert {"autograder.sandbox.run", "autograder.sandbox.inside.harness"} <= inner
    wrong = {name: sorted(imports(name, path, set(known)) & inner)
             for name, path in known.items() if not in_sandbox(name)}
    wrong = {name: found for name, found in wrong.items() if found}
    assert wrong == {}, f"imports of the sandbox's modules from outside it: {wrong}"


ASSIGNMENT_WORDS = r"\b(Q[1-5]r?|Kb\w*|Kj\w*|fingers?|one-finger|6x6|week\d)\b"
"""Words of the bundled assignments (their question ids, matrices, fingers, shapes)."""


def code_text(path: Path) -> list[tuple[int, str]]:
    """The names and string constants of a module's code, not its docstrings or comments."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                       ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr)
                  and isinstance(node.body[0].value, ast.Constant)}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and id(node) not in docstrings:
            found.append((node.lineno, node.value))
        elif isinstance(node, ast.Name):
            found.append((node.lineno, node.id))
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.arg, ast.Attribute)):
            found.append((node.lineno, getattr(node, "name", None) or getattr(node, "arg", None)
                          or node.attr))
    return found


def test_the_grader_knows_no_assignment():
    import re

    words = re.compile(ASSIGNMENT_WORDS)
    found = [f"{path.relative_to(ROOT)}:{line}: {text[:60]!r}"
             for path in modules("autograder").values()
             for line, text in code_text(path) if words.search(text)]
    assert not found, "\n".join(found)


def test_what_runs_inside_the_sandbox_imports_nothing_of_the_graders():
    inside = {name: path for name, path in modules("autograder").items()
              if name.startswith(SANDBOX + ".inside")}
    assert {f"{SANDBOX}.inside.harness", CODEC} <= set(inside)
    for name, path in inside.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import)
                 for alias in node.names}
        found |= {node.module or "" for node in ast.walk(tree)
                  if isinstance(node, ast.ImportFrom)}
        assert not {m for m in found if m.partition(".")[0] in
                    ("autograder", "reference", "assignment", "templates")}, name


NAMED_PATH = r"(?<![\w/.])(?:tests|autograder|reference|benchmarks|docs)/[\w./-]+\.(?:py|md)\b"
"""A file of this repository as the docs and docstrings name it (a test module, a page of
docs), not one that only looks like it (Gradescope's ``/autograder/results``, a path inside
an archive)."""


def test_every_file_the_docs_and_docstrings_name_exists():
    import re

    named = re.compile(NAMED_PATH)
    texts = [ROOT / "README.md", *(ROOT / "docs").rglob("*.md")] + [
        path for folder in ("autograder", "reference", "tests", "benchmarks", "assignment")
        for path in (ROOT / folder).rglob("*.py")
        if not {"adversarial", "fixtures", "__pycache__"} & set(path.parts)]
    missing = {f"{path.relative_to(ROOT)}: {name}" for path in texts
               for name in named.findall(path.read_text(encoding="utf-8"))
               if not (ROOT / name).exists()}
    assert not missing, "\n".join(sorted(missing))
