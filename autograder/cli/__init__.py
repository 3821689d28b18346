"""The ``graspgrade`` command (``main``), one module per group of verbs."""
