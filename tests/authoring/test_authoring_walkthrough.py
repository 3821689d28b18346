"""docs/authoring.md's "Authoring an assignment" walk-through, done exactly as written: its
files are written into a fresh folder, its commands run there, and its output is what they
print."""

import re
import subprocess
import sys
from pathlib import Path

AUTHORING = Path(__file__).resolve().parents[2] / "docs" / "authoring.md"


def walk_through() -> tuple[dict[str, str], list[str], list[str]]:
    """The section's files (a block whose first line is ``# path``), commands and the
    output it promises."""
    text = AUTHORING.read_text(encoding="utf-8")
    section = text.split("## Authoring an assignment", 1)[1].split("\n## ", 1)[0]
    files, commands, output = {}, [], []
    for language, body in re.findall(r"```(\w+)\n(.*?)```", section, re.S):
        first, _, rest = body.partition("\n")
        if language in ("python", "toml") and first.startswith("# "):
            files[first[2:].strip()] = rest
        elif language == "bash":
            commands += [line for line in body.splitlines() if line.strip()]
        elif language == "text":
            output += [line for line in body.splitlines() if line.strip()]
    return files, commands, output


def run(command: str, folder: Path) -> str:
    words = command.split()
    assert words[0] == "graspgrade"
    done = subprocess.run([sys.executable, "-m", "autograder.cli", *words[1:]], cwd=folder,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr, done.stderr
    return done.stdout


def test_the_authoring_walk_through_builds_and_grades_an_assignment(tmp_path):
    files, commands, promised = walk_through()
    assert {"springs/assignment.toml", "springs/answers.py"} <= set(files)
    for name, body in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body, encoding="utf-8")
    outputs = [run(command, tmp_path) for command in commands]
    assert "Reference answers: Springs" in outputs[0]
    for line in promised:
        assert line in outputs[-1], f"docs/authoring.md promises {line!r}; got:\n{outputs[-1]}"


def test_a_mistake_no_reference_can_show_is_named_to_the_author(tmp_path):
    files, _, _ = walk_through()
    for name, body in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(body, encoding="utf-8")
    toml = tmp_path / "springs" / "assignment.toml"
    toml.write_text(toml.read_text(encoding="utf-8").replace(
        "[[question]]", '[mistakes.swapped]\ntext = "k1 and k2 swapped."\nswitch = "swapped"\n\n'
        "[[question]]", 1), encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "autograder.cli", "reference", "--assignment",
                           "springs"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "warning: mistake 'swapped' can never be detected" in done.stderr
