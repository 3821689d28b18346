"""Geometric stiffness from the grasp force, left finger only (the week-3 starter, unchanged).

Follow a small body twist t through the finger: the contact frame moves by Jbtranᵀ t, the
finger follows what the contact transmits, and the difference of the two frames (ΔJ) turns
the grasp force.  Kj is the derivative of the body force change by t.
"""
from sympy import Matrix, cos, eye, pi, simplify, sin, symbols, zeros

w, link, fn = symbols("w link fn")
t = Matrix(symbols("dx dy dz thx thy thz"))


def Jbtran(rx, ry, rz, thx, thy, thz):
    Rx = Matrix([[1, 0, 0], [0, cos(thx), -sin(thx)], [0, sin(thx), cos(thx)]])
    Ry = Matrix([[cos(thy), 0, sin(thy)], [0, 1, 0], [-sin(thy), 0, cos(thy)]])
    Rz = Matrix([[cos(thz), -sin(thz), 0], [sin(thz), cos(thz), 0], [0, 0, 1]])
    A = Rx * Ry * Rz
    S = Matrix([[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]])
    return A.row_join(zeros(3)).col_join((S * A).row_join(A))


def skew(v):
    return Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


Jb1 = Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2)
J1 = Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])
H = eye(3).row_join(zeros(3))

contact_twist = Jb1.T * t
dq = (H * J1).inv() * H * contact_twist  # the joints follow the transmitted motion
relative = J1 * dq - contact_twist  # fingertip frame minus contact frame
dtheta = relative[3:6, 0]
d = relative[0:3, 0]
dJ = skew(dtheta).row_join(zeros(3)).col_join(skew(d).row_join(skew(dtheta)))
f = Matrix([0, 0, -fn, 0, 0, 0])  # grasp force in the contact frame
dF1 = -Jb1 * dJ * f

# Q3: add the right finger here; Q4: add rolling with fingertip radius r
Kjtotal = simplify(dF1.jacobian(t))
print(Kjtotal)
