# Dave follows the paper's notation: r is the half-width, R the fingertip radius, f the
# grasp force, unit links, and numeric angles.
import math

import sympy as sp

r, R, f, k_a, k_b, k_c, k_q = sp.symbols("r R f k_a k_b k_c k_q")
u = sp.Matrix(sp.symbols("u1:7"))


def hat(v):
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def contact(x, a):
    Ry = sp.Matrix([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    Rz = sp.Matrix([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    A = (Ry * Rz).applyfunc(lambda e: round(e, 12))
    return sp.Matrix(sp.BlockMatrix([[A, sp.zeros(3)], [hat([x, 0, 0]) * A, A]]))


hand = [(contact(-r, -math.pi / 2),
         sp.Matrix([[0, -1, -1], [1, 0, 0], [0, 1, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])),
        (contact(r, math.pi / 2),
         sp.Matrix([[0, -1, -1], [1, 0, 0], [0, -1, 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]]))]
H3, H4 = sp.eye(6)[:3, :], sp.eye(6)[[0, 1, 2, 5], :]


def Kb_of(H, springs, Ctip):
    return sum((T * H.T * (H * (J * springs.inv() * J.T + Ctip) * H.T).inv() * H * T.T
                for T, J in hand), sp.zeros(6)).applyfunc(sp.nsimplify)


Kb = Kb_of(H3, sp.diag(k_a, k_b, k_c), sp.zeros(6))
Kb_soft = Kb_of(H4, sp.diag(k_a, k_a, k_a), sp.diag(0, 0, 0, 1 / k_q, 1 / k_q, 1 / k_q))


def Kj_of(rho):
    change = sp.zeros(6, 1)
    for T, J in hand:
        rel = J * (H3 * J).inv() * H3 * T.T * u - T.T * u
        turn = rel[3:, 0]
        slide = rel[:3, 0] + rho * sp.Matrix([turn[1], -turn[0], 0])
        dJ = sp.Matrix(sp.BlockMatrix([[hat(turn), sp.zeros(3)], [hat(slide), hat(turn)]]))
        change -= T * dJ * sp.Matrix([0, 0, -f, 0, 0, 0])
    return change.jacobian(u).applyfunc(sp.nsimplify).applyfunc(sp.factor)


Kj = Kj_of(0)
Kj_roll = Kj_of(R)
rc = sp.solve(Kj_roll[5, 5], R)
c_table = sp.Matrix(4, 5, lambda i, j: 4 * (i + 2) - (j + 2) * (j + 3) // 2)
min_fingers = 6
