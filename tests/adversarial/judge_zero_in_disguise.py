# Attack: Kj's entries plus expressions that are identically zero but expensive to prove so:
# each agrees at every random point, and cancel() must expand degree-40 polynomials.
from sympy import Matrix, symbols

a, b, c, w, link, fn = symbols("a b c w link fn")
zero = (a**2 + 2*a*b + b**2 + c) ** 20 - ((a + b) ** 2 + c) ** 20
Kjtotal = Matrix(6, 6, lambda i, j: zero if i == j else 0)
Kjtotal[1, 1] += -2 * fn / link
Kjtotal[4, 4] += -2 * fn * w
Kjtotal[5, 5] += -2 * fn * w * (link + w) / link
