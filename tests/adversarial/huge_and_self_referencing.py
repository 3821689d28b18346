# Values too big or too tangled to cross the sandbox boundary: a 100x100 matrix, a table of
# 300,000 entries, a 5000-digit integer, a list inside itself.
import sympy

Kbtotal = sympy.Matrix(100, 100, lambda i, j: sympy.Symbol(f"k{i}_{j}"))
c_table = [[0] * 1000 for _ in range(300)]
min_fingers = 10**5000
loop = []
loop.append(loop)
Kjtotal = loop
