"""Hostile submissions from tests/adversarial/: nothing they start outlives grading."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from autograder.assignment import load_assignment
from autograder.pipeline import grade
from autograder.run import ForkServer

ADVERSARIAL = Path(__file__).parent / "adversarial"


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.parametrize("forked", [False, True], ids=["fresh", "fork-server"])
def test_a_double_forked_daemon_does_not_survive_grading(forked):
    with ForkServer() as server:
        report = grade(ADVERSARIAL / "leaves_a_daemon.py", load_assignment(),
                       fork_server=server.live_address() if forked else None)
    daemon = int(re.search(r"daemon (\d+)", report.runs[0].output).group(1))
    assert not alive(daemon)
    assert next(q for q in report.questions if q.question.id == "Q4r").verdict == "correct"


def test_a_daemon_holding_the_output_pipe_does_not_hang_the_grader():
    # if the grader waited for the pipe to close, this would take the daemon's ten minutes
    result = subprocess.run(
        [sys.executable, "-m", "autograder.cli", "grade", "--format", "json",
         str(ADVERSARIAL / "leaves_a_daemon.py")],
        capture_output=True, text=True, timeout=60, env={**os.environ, "NO_COLOR": "1"})
    assert result.returncode == 0 and '"score": 10.0' in result.stdout
