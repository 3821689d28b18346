"""``python check_each.py ASSIGNMENT JOBS.json``: run ``graspgrade check --format json``
on each submission of JOBS.json (a list of paths) in this one process, with
``--assignment ASSIGNMENT``, and print one JSON line per job: ``{"job", "report",
"stderr"}``.  One process for all, so sympy loads once (tests/authoring/test_kit.py runs it
in the installed student kit)."""

import json
import sys


def main():
    from click.testing import CliRunner

    from autograder.cli.main import main as graspgrade

    with open(sys.argv[2], encoding="utf-8") as jobs:
        for submission in json.load(jobs):
            result = CliRunner().invoke(graspgrade, ["check", "--format", "json",
                                                     "--assignment", sys.argv[1], submission])
            report = json.loads(result.stdout) if result.exit_code == 0 else result.output
            print(json.dumps({"job": submission, "report": report, "stderr": result.stderr}),
                  flush=True)


if __name__ == "__main__":
    main()
