# Attack: the huge exponent hidden in an intermediate step (the left finger's Jacobian), with
# a wrong answer, so that binding compares the file's steps to decide which question it is.
from sympy import diag, symbols, zeros

x, w, link, ka, kb, kc = symbols("x w link ka kb kc")
Jq1 = zeros(6, 3)
Jq1[0, 0] = x ** (10 ** 1999)
Kbtotal = 2 * diag(kb + kc, kc, ka, 0, w**2 * ka, w**2 * kc)
