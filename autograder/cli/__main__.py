"""``python -m autograder.cli``: the ``graspgrade`` command."""

from autograder.cli.main import entry

entry()
