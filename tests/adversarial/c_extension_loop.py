# A busy loop inside one C call that never checks for signals: the alarm cannot interrupt
# it, so the kill from outside must.
import sympy

r_crit = sympy.Symbol("w")
total = sum(range(10**12))
