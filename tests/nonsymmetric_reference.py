"""A reference answer that is not symmetric, so that "transposed" can be told apart."""

import sympy as sp

from reference.example2 import link, w
from reference.fingers import left_finger


def left_wrench_map() -> sp.Matrix:
    """Jbtran of Example 2's left contact."""
    return left_finger(w, link, sp.eye(3)).wrench_map
