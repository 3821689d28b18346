"""Q3, Q4 and Q4r: both fingers, then rolling fingertips of radius r."""
from sympy import Matrix, cos, eye, factor, pi, sin, solve, symbols, zeros

w, link, fn, r = symbols("w link fn r", positive=True)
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


fingers = [
    (Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2),
     Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])),
    (Jbtran(w, 0, 0, 0, pi / 2, pi / 2),
     Matrix([[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]])),
]
H = eye(3).row_join(zeros(3))


def Kj(radius):
    dF = zeros(6, 1)
    for Jbi, Ji in fingers:
        contact_twist = Jbi.T * t
        relative = Ji * (H * Ji).inv() * H * contact_twist - contact_twist
        dtheta = relative[3:6, 0]
        d = relative[0:3, 0] + Matrix([radius * dtheta[1], -radius * dtheta[0], 0])  # rolling
        dJ = skew(dtheta).row_join(zeros(3)).col_join(skew(d).row_join(skew(dtheta)))
        dF += -Jbi * dJ * Matrix([0, 0, -fn, 0, 0, 0])
    return dF.jacobian(t).applyfunc(factor)


Kjtotal = Kj(0)
Kjtotal_rolling = Kj(r)
r_crit = solve(Kjtotal_rolling[5, 5], r)[0]  # where the θz stiffness changes sign
