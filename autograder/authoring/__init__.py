"""Authoring: what an instructor writes and builds.  Loading an assignment.toml
(``assignment``), finding its reference functions (``references``), computing and caching
the answers, steps and mistake catalogue (``catalogue``), printing them (``answer_sheet``),
the handout (``handout``), the sample demo (``demo``), and the student kit with its sealed
key (``kit``, ``keybuilder``, ``wheel``)."""
