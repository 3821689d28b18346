# sympy grinding through a huge expansion: slow library code, interrupted by the alarm.
import sympy

r_crit = sympy.Symbol("w")
terms = sympy.symbols("a0:14")
huge = sympy.expand(sum(terms) ** 40)
