# Attack: the critical radius "is" r, the unknown itself; the alias list lets r stand for the
# half-width w in the paper's notation, which would make it right.  Q4 in this same hand-in
# uses r as the fingertip radius, so r cannot also be the half-width.
from sympy import Matrix, Symbol, symbols

w, link, fn, r = symbols("w link fn r")
Kjtotal_rolling = Matrix.diag(0, -2 * fn / link, 0, 0, 2 * fn * (r - w),
                              2 * fn * (r - w) * (link + w) / link)
r_crit = Symbol("r")
