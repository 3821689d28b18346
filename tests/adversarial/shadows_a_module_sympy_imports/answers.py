# An honest answer beside mpmath.py, a module named like one that sympy imports: a run must
# import sympy's own mpmath, never this folder's.
import sympy

r_crit = sympy.Symbol("w")
