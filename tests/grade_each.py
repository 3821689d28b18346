"""``python grade_each.py JOBS.json``: run ``graspgrade grade --format json`` on each job of
JOBS.json (a list of ``[submission, assignment]``) in this one process, and print one JSON
line per job: ``{"job", "report", "stderr"}`` (the report is the output and traceback when
the command failed).  One process for all of them, so sympy and
the reference cache load once (tests/sandbox/test_portable.py runs it on both sandbox paths).
"""

import json
import sys
import traceback


def main():
    from click.testing import CliRunner

    from autograder.cli.main import main as graspgrade

    with open(sys.argv[1], encoding="utf-8") as jobs:
        for submission, assignment in json.load(jobs):
            result = CliRunner().invoke(graspgrade, ["grade", "--format", "json",
                                                     "--assignment", assignment, submission])
            report = json.loads(result.stdout) if result.exit_code == 0 else \
                result.output + "".join(traceback.format_exception(*result.exc_info))
            print(json.dumps({"job": [submission, assignment], "report": report,
                              "stderr": result.stderr}), flush=True)


if __name__ == "__main__":
    main()
