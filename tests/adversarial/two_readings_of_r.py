# Attack: Kj written with r for the half-width, the rolling Kj with r for the fingertip radius,
# and the critical radius "r": one reading of r would make each right, but not both at once.
from sympy import diag, symbols

w, link, fn, r = symbols("w link fn r")
Kjtotal = diag(0, -2 * fn / link, 0, 0, -2 * fn * r, -2 * fn * r * (link + r) / link)
Kjtotal_rolling = diag(0, -2 * fn / link, 0, 0, 2 * fn * (r - w), 2 * fn * (r - w) * (link + w) / link)
r_crit = r
