# An endless loop in pure Python: the alarm inside the sandbox stops it.
import sympy

r_crit = sympy.Symbol("w")
while True:
    pass
