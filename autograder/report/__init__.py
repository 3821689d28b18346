"""The report: what grading found, as data (``model``, with the student view), written
through templates (``render``), with student text made harmless for every output
(``safetext``), failures worded as Python words them (``failures``) and the notebook as it
ran (``notebook_page``)."""
