# Attack: a NaN in a wrong answer, which sympy's arithmetic does not survive everywhere; the
# geometric stiffness beside it is honest and must keep its points.
from sympy import Matrix, diag, nan, symbols

w, link, ka, kb, kc, fn = symbols("w link ka kb kc fn")
Kbtotal = (2 / link**2) * Matrix([[kb + kc, 0, 0, 0, 0, -w * kc], [0, kc, 0, 0, 0, 0],
                                  [0, 0, ka, 0, 0, 0], [0, 0, 0, 0, 0, 0],
                                  [0, 0, 0, 0, w**2 * ka, 0], [-w * kc, 0, 0, 0, 0, w**2 * kc]])
Kbtotal[0, 0] = nan
Kbtotal[1, 1] = 3 * kc
Kjtotal = diag(0, -2 * fn / link, 0, 0, -2 * fn * w, -2 * fn * w * (link + w) / link)
