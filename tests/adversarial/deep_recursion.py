# Recursion without a base case: Python's recursion limit stops it.
import sympy

r_crit = sympy.Symbol("w")


def stiffness(level):
    return stiffness(level + 1)


Kbtotal = stiffness(0)
