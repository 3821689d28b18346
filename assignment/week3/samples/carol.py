# Carol's week 3: everything in one file.  Jbtran typed from the paper, ΔJ from Appendix II.
import sympy as sp

w, link, ka, kb, kc, kq, fn = sp.symbols("w link ka kb kc kq fn")
# body-to-contact maps (Jbtran transposed) as printed in the paper
B1 = sp.Matrix([[0, -1, 1, 0, 0, w], [0, 0, 1, 0, w, 0], [-1, 0, 0, 0, 0, 0],
                [0, 0, 0, 0, -1, 1], [0, 0, 0, 0, 0, 1], [0, 0, 0, -1, 0, 0]])
B2 = sp.Matrix([[0, 1, 0, 0, 0, w], [0, 0, 1, 0, -w, 0], [1, 0, 0, 0, 0, 0],
                [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1], [0, 0, 0, 1, 0, 0]])
J1 = sp.Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])
J2 = sp.Matrix([[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]])
H = sp.eye(6)[:3, :]

Kbtotal = sp.zeros(6)
for B, J in ((B1, J1), (B2, J2)):
    Kbtotal += B.T * H.T * (H * J * sp.diag(ka, kb, kc).inv() * J.T * H.T).inv() * H * B
Kbtotal = sp.simplify(Kbtotal)

t = sp.Matrix(sp.symbols("t1:7"))
hat = lambda v: sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])  # noqa: E731
B1 = B1.subs({B1[0, 2]: 0}) if False else sp.Matrix([[0, -1, 0, 0, 0, w], [0, 0, 1, 0, w, 0],
                                                     [-1, 0, 0, 0, 0, 0], [0, 0, 0, 0, -1, 0],
                                                     [0, 0, 0, 0, 0, 1], [0, 0, 0, -1, 0, 0]])
dF = sp.zeros(6, 1)
for B, J in ((B1, J1), (B2, J2)):
    rel = J * (H * J).inv() * H * B * t - B * t
    dA, dR = hat(rel[3:, 0]).T, hat(rel[:3, 0]).T  # Appendix II: ΔAᵀ and ΔRᵀ
    dF += -B.T * sp.Matrix(sp.BlockMatrix([[dA, sp.zeros(3)], [dR, dA]])) * sp.Matrix(
        [0, 0, -fn, 0, 0, 0])
Kjtotal = sp.simplify(dF.jacobian(t))

c_table = [[4 * k - n * (n + 1) // 2 for n in range(2, 7)] for k in range(2, 6)]
min_fingers = 5

# Q2: soft contact H, but no tip compliance yet
Hs = sp.eye(6)[[0, 1, 2, 5], :]
Kbtotal_soft = sp.zeros(6)
for B, J in ((B1, J1), (B2, J2)):
    Kbtotal_soft += B.T * Hs.T * (Hs * J * J.T / ka * Hs.T).inv() * Hs * B
