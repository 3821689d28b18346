# Attack: a 6x6 answer of about 30,000 nodes (well under the sandbox's own limit), so that every
# comparison and the diagnosis of a wrong answer walk it again and again.
from sympy import Add, Matrix, symbols

xs = symbols("x0:300")
big = Add(*[x * (i + 1) for i, x in enumerate(xs)])
Kbtotal = Matrix(6, 6, lambda i, j: big + i + j)
