"""sympy and mpmath, imported on first use.

Reading an assignment.toml needs the kinds of answer, and starting a submission's runs needs
the assignment; importing sympy takes about 0.3 s, better spent while the sandbox's children
start.  So the modules read before that (the kinds, the key's hashing) take sympy from here:
a module object that imports itself when an attribute is first asked for.
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType


def lazily(name: str) -> ModuleType:
    """The module ``name``, imported when first used (at once if it already is)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


sympy = lazily("sympy")
mpmath = lazily("mpmath")
