# Erin ran out of time: the file does not parse.
import sympy as sp
Kbtotal = sp.Matrix([[1, 0], [0, 1]]
