"""Grading a submission, stage by stage (``pipeline``): run (the sandbox), bind, judge
(``verdicts``), trace, score; the report and its rendering are :mod:`autograder.report`."""
