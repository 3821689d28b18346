# Attack: one entry x**(10**1999).  Evaluating it at a rational point builds an integer of
# astronomic size, inside Python's big-integer arithmetic, where no alarm can interrupt.
from sympy import Matrix, Symbol, zeros

x = Symbol("x")
Kbtotal = zeros(6)
Kbtotal[0, 0] = x ** (10 ** 1999)
