"""Running a course's grading: reading LMS downloads (``downloads``), grading a class
(``batch``) into a gradebook (``gradebook``), a person's decisions (``overrides``,
``review``), Gradescope's autograder (``gradescope``) and the grade exports (``lms/``)."""
