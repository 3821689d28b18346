"""Q1 and Q2: the starter extended with the right finger, then soft fingers with Ctip."""
from sympy import Matrix, cos, diag, eye, pi, simplify, sin, symbols, zeros

w, link, ka, kb, kc, kq = symbols("w link ka kb kc kq", positive=True)


def Jbtran(rx, ry, rz, thx, thy, thz):
    Rx = Matrix([[1, 0, 0], [0, cos(thx), -sin(thx)], [0, sin(thx), cos(thx)]])
    Ry = Matrix([[cos(thy), 0, sin(thy)], [0, 1, 0], [-sin(thy), 0, cos(thy)]])
    Rz = Matrix([[cos(thz), -sin(thz), 0], [sin(thz), cos(thz), 0], [0, 0, 1]])
    A = Rx * Ry * Rz
    S = Matrix([[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]])
    return A.row_join(zeros(3)).col_join((S * A).row_join(A))


Jb = [Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2), Jbtran(w, 0, 0, 0, pi / 2, pi / 2)]
J = [Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]]),
     Matrix([[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]])]


def grasp_stiffness(H, Ktheta, Ctip):
    K = zeros(6)
    for Jbi, Ji in zip(Jb, J):
        Cf = Ji * Ktheta.inv() * Ji.T + Ctip
        K += Jbi * H.T * (H * Cf * H.T).inv() * H * Jbi.T
    return simplify(K)


H = eye(3).row_join(zeros(3))
Kbtotal = grasp_stiffness(H, diag(ka, kb, kc), zeros(6))

H_soft = H.col_join(Matrix([[0, 0, 0, 0, 0, 1]]))  # also the torsion about the normal
Ctip = diag(0, 0, 0, 1 / kq, 1 / kq, 1 / kq)
Kbtotal_soft = grasp_stiffness(H_soft, diag(ka, ka, ka), Ctip)
