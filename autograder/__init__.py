"""The grader: run untrusted submissions, bind their answers, judge, score and report.

One subpackage per room of the pipeline: ``sandbox`` runs a hand-in's files (its host side
here, what runs confined in ``sandbox/inside``), ``grading`` binds the values to questions,
judges them (``judging``, with a module per kind of answer), traces and scores them, and
``report`` renders what was found; ``course`` is the TA's batch, gradebook and exports,
``authoring`` the instructor's assignments, handouts and kits, ``cli`` the commands.  Nothing
here knows a particular assignment.
"""

import logging
import warnings

__version__ = "0.1.0"


def quiet_libraries() -> None:
    """Library chatter (deprecation warnings, nbformat's log of an invalid notebook) is for
    developers: a report says what went wrong in its own words."""
    warnings.simplefilter("ignore")
    logging.getLogger("traitlets").setLevel(logging.CRITICAL)
