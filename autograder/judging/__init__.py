"""Judging: is a value the right answer, and if not, which mistake made it?  One judge
(``judge``) over a truth (``truth``): the reference's values (``reference_truth``, with
``compare``) or the student kit's sealed key (``sealed_truth``, ``key``, ``hashing``); the
kinds of answer (``kinds/``); intermediate steps by name (``chain``)."""
