# %% [markdown]
# ## Q3 The grasp force's own stiffness
# Add the right finger to the geometric term; `Kjtotal` must match eq (30).

# %%
"""Week 3 — the grasp force's own stiffness (geometric term, Cutkosky & Kao 1989, eq 30).

Squeezing the block with a force fn makes a small motion of the block turn that force.  Follow
a small body twist t through one finger: the contact frame moves by Jbtranᵀ t, the finger
follows only what the contact transmits, and the two frames end up slightly apart.  Their
relative rotation dθ (and, for round tips, the rolling of the contact point) builds

    ΔJ = [[S(dθ), 0], [S(d), S(dθ)]]

and the grasp force (0, 0, -fn, 0, 0, 0) changes the body wrench by -Jbtran ΔJ f.  Kj is the
derivative of that change by t.

Q3: add the right finger; Kjtotal must match eq (30).
Q4: fingertips of radius r roll; name the result Kjtotal_rolling and the radius at which its
    bottom-right entry stops being negative r_crit.
"""
from sympy import Matrix, cos, eye, factor, pi, sin, solve, symbols, zeros

w, link, fn, r = symbols("w link fn r")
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


fingers = [(Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2),
            Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1],
                    [-1, 0, 0]]))]
# BEGIN SOLUTION
fingers.append((Jbtran(w, 0, 0, 0, pi / 2, pi / 2),
                Matrix([[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], [0, 1, 1],
                        [1, 0, 0]])))
# END SOLUTION
# BEGIN STARTER
# Q3: append the right finger here (see Kb_left-finger.py).
# END STARTER
H = eye(3).row_join(zeros(3))


def geometric_stiffness(radius):
    """Kj for fingertips of the given radius (0: sharp points)."""
    change = zeros(6, 1)
    for Jb, J in fingers:
        contact_twist = Jb.T * t
        dq = (H * J).inv() * H * contact_twist  # the joints follow the transmitted motion
        relative = J * dq - contact_twist  # fingertip frame minus contact frame
        dtheta = relative[3:6, 0]
        d = relative[0:3, 0]
        # BEGIN SOLUTION
        # Rolling by dθ_l, dθ_m moves the contact point by r·dθ along the surface.
        d = d + Matrix([radius * dtheta[1], -radius * dtheta[0], 0])
        # END SOLUTION
        # BEGIN STARTER
        # Q4: add the rolling translation of the contact point to d.
        # END STARTER
        dJ = skew(dtheta).row_join(zeros(3)).col_join(skew(d).row_join(skew(dtheta)))
        change += -Jb * dJ * Matrix([0, 0, -fn, 0, 0, 0])
    return change.jacobian(t).applyfunc(factor)


Kjtotal = geometric_stiffness(0)
print("Kjtotal =", Kjtotal)

# %% [markdown]
# ## Q4 Rolling fingertips
# With hemispherical tips of radius r, name the geometric stiffness `Kjtotal_rolling` and the
# critical radius `r_crit`.

# %%
# BEGIN SOLUTION
Kjtotal_rolling = geometric_stiffness(r)
r_crit = solve(Kjtotal_rolling[5, 5], r)[0]
print("Kjtotal_rolling =", Kjtotal_rolling, " r_crit =", r_crit)
# END SOLUTION
# BEGIN STARTER
# Q4: Kjtotal_rolling = geometric_stiffness(r); r_crit = the root of its entry [5, 5]
# END STARTER
