# %% [markdown]
# # Week 3: grasp stiffness analysis
# Run the cells in order. Each question's answer goes into the variable its section names;
# the grader looks for those names first. See handout.md for the questions in full.

# %%
"""Week 3 — direct stiffness of the Example 2 grasp (Cutkosky & Kao 1989).

A block of half-width w is held between two planar three-joint fingers.  This script follows
one finger from its joint springs to the stiffness it gives the block:

    Cf = J Kθ⁻¹ Jᵀ (+ Ctip)         fingertip compliance, in the contact frame (l, m, n)
    Kp = Hᵀ (H Cf Hᵀ)⁻¹ H           what the contact lets through
    Kb_i = Jbtran Kp Jbtranᵀ        seen from the block

and sums the fingers.  Twists and wrenches are ordered translations first:
(dx, dy, dz, θx, θy, θz) and (fx, fy, fz, mx, my, mz).

Q1: add the right finger and check Kbtotal against eq (29).
Q2: give both fingers soft tips (see the handout) and name the result Kbtotal_soft.
"""
from sympy import Matrix, cos, diag, eye, pi, simplify, sin, symbols, zeros

w, link, ka, kb, kc, kq = symbols("w link ka kb kc kq")


def Jbtran(rx, ry, rz, thx, thy, thz):
    """Contact wrench -> body wrench for a contact at (rx, ry, rz), turned by Rx·Ry·Rz."""
    Rx = Matrix([[1, 0, 0], [0, cos(thx), -sin(thx)], [0, sin(thx), cos(thx)]])
    Ry = Matrix([[cos(thy), 0, sin(thy)], [0, 1, 0], [-sin(thy), 0, cos(thy)]])
    Rz = Matrix([[cos(thz), -sin(thz), 0], [sin(thz), cos(thz), 0], [0, 0, 1]])
    A = Rx * Ry * Rz
    S = Matrix([[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]])  # S(r) v = r × v
    return A.row_join(zeros(3)).col_join((S * A).row_join(A))


# The left contact sits at x = -w; its frame is the body frame turned -pi/2 about y, then
# -pi/2 about z, so that n (the third axis) points into the block.
Jb_left = Jbtran(-w, 0, 0, 0, -pi / 2, -pi / 2)
# Its Jacobian maps the joint rates (a, b, c) to the fingertip twist in (l, m, n).
J_left = Matrix([[0, -link, -link], [link, 0, 0], [0, link, 0], [0, 0, 0], [0, 1, 1], [-1, 0, 0]])
fingers = [(Jb_left, J_left)]

# %% [markdown]
# ## Q1 Direct stiffness of the two-finger grasp
# Add the right finger, then compare `Kbtotal` with the paper's eq (29).

# %%
# BEGIN SOLUTION
# The right finger mirrors it: x = +w, turned +pi/2 about y and z; its joint b moves the
# tip the other way along n, and its joint a turns it the other way about n.
Jb_right = Jbtran(w, 0, 0, 0, pi / 2, pi / 2)
J_right = Matrix([[0, -link, -link], [link, 0, 0], [0, -link, 0], [0, 0, 0], [0, 1, 1], [1, 0, 0]])
fingers.append((Jb_right, J_right))
# END SOLUTION
# BEGIN STARTER
# Q1: append the right finger (Jb_right, J_right) here.
# END STARTER


def grasp_stiffness(H, Ktheta, Ctip):
    """Sum over the fingers of Jbtran Hᵀ (H Cf Hᵀ)⁻¹ H Jbtranᵀ."""
    total = zeros(6)
    for Jb, J in fingers:
        Cf = J * Ktheta.inv() * J.T + Ctip
        Kp = H.T * (H * Cf * H.T).inv() * H
        total += Jb * Kp * Jb.T
    return simplify(total)


# A point contact with friction passes the three forces and no moment.
H = eye(3).row_join(zeros(3))
Kbtotal = grasp_stiffness(H, diag(ka, kb, kc), zeros(6))
print("Kbtotal =", Kbtotal)

# %% [markdown]
# ## Q2 Soft fingers with compliant tips
# Let each contact also pass the moment about its normal, give the tips a rotational
# compliance 1/kq, take kb = kc = ka, and name the total `Kbtotal_soft`.

# %%
# BEGIN SOLUTION
# Q2: a soft finger also resists twisting about its normal n, so H gains the row that picks
# the moment about n.  That direction needs a compliance of its own, the tip's: without
# Ctip, H Cf Hᵀ is singular.  All joint springs equal ka here.
H_soft = H.col_join(Matrix([[0, 0, 0, 0, 0, 1]]))
Ctip = diag(0, 0, 0, 1 / kq, 1 / kq, 1 / kq)
Kbtotal_soft = grasp_stiffness(H_soft, diag(ka, ka, ka), Ctip)
print("Kbtotal_soft =", Kbtotal_soft)
# END SOLUTION
# BEGIN STARTER
# Q2: build H_soft (4x6) and Ctip, then
# Kbtotal_soft = grasp_stiffness(H_soft, diag(ka, ka, ka), Ctip)
# END STARTER
