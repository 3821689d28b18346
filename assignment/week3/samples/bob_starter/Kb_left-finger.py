"""Direct stiffness of the Example 2 grasp, left finger only (the week-3 starter, unchanged).

Steps: the contact frame's wrench map Jbtran, the finger Jacobian J, the fingertip
compliance Cf = J Kθ⁻¹ Jᵀ, the stiffness through the contact Kp = Hᵀ (H Cf Hᵀ)⁻¹ H, and its
image in the body frame Jbtran Kp Jbtranᵀ.  Twists and wrenches: translations first.
"""
from sympy import Matrix, cos, diag, eye, pi, simplify, sin, symbols, zeros

w, link, ka, kb, kc = symbols("w link ka kb kc")


def Jbtran(rx, ry, rz, thx, thy, thz):
    """Contact wrench -> body wrench, for a contact at (rx, ry, rz) turned by Rx·Ry·Rz."""
    Rx = Matrix([[1, 0, 0], [0, cos(thx), -sin(thx)], [0, sin(thx), cos(thx)]])
    Ry = Matrix([[cos(thy), 0, sin(thy)], [0, 1, 0], [-sin(thy), 0, cos(thy)]])
    Rz = Matrix([[cos(thz), -sin(thz), 0], [sin(thz), cos(thz), 0], [0, 0, 1]])
    A = Rx * Ry * Rz
    S = Matrix([[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]])
    return A.row_join(zeros(3)).col_join((S * A).row_join(A))


# left contact: x = -w, frame turned -pi/2 about y, then -pi/2 about z
Jb1 = Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2)
# left finger Jacobian in its contact frame (l, m, n); columns: joints a, b, c
J1 = Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])
Ktheta = diag(ka, kb, kc)
H = eye(3).row_join(zeros(3))  # point contact with friction: forces only

Cf1 = J1 * Ktheta.inv() * J1.T
Kp1 = H.T * (H * Cf1 * H.T).inv() * H
Kb1 = Jb1 * Kp1 * Jb1.T

# Q1: add the right finger's contribution here
Kbtotal = simplify(Kb1)
print(Kbtotal)
