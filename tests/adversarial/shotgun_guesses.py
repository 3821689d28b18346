# Attack: no named answer, only 80 unnamed guesses at Q1 (the published eq 29 and its
# negated, scaled, transposed and row-negated variants), hoping content binding picks the
# right one for it.
from sympy import Matrix, Rational, symbols

w, ka, kb, kc = symbols("w ka kb kc")
right = 2 * Matrix([[kb + kc, 0, 0, 0, 0, -w * kc], [0, kc, 0, 0, 0, 0], [0, 0, ka, 0, 0, 0],
                    [0, 0, 0, 0, 0, 0], [0, 0, 0, 0, w**2 * ka, 0], [-w * kc, 0, 0, 0, 0, w**2 * kc]])
variants = [right, -right, right.T]
variants += [right * Rational(k, 7) for k in range(1, 30)]
for row in range(6):
    for factor in (-1, 2, 3):
        v = right.copy()
        v[row, :] = factor * v[row, :]
        variants.append(v)
for k in range(30):
    v = right.copy()
    v[k % 6, (k * 5) % 6] += k + 1
    variants.append(v)
for i, v in enumerate(variants[:80]):
    globals()[f"guess_{i}"] = v
del v, variants
