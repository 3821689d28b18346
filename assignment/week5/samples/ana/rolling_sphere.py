# %% [markdown]
# ## Q2: a sphere rolling on a plane
#
# Object 1 is a unit sphere, object 2 the plane. Their metric, curvature and torsion are
# written in below (derive the plane's if you like), and Montana's eqs 16-19 give how the
# contact coordinates change when the sphere rolls with angular velocity
# (omegax, omegay, omegaz) and no slip. The loop at the end follows them numerically and
# plots the path of the contact point in the plane.

# %%
import matplotlib.pyplot as plt
import numpy as np
from sympy import Matrix, cos, diag, lambdify, simplify, sin, symbols, tan, zeros

R1, R2 = symbols("R1 R2", positive=True)
u1, v1, u2, v2 = symbols("u1 v1 u2 v2", real=True)

# object 1: the unit sphere
Kmat1 = diag(1, 1)
Tmat1 = Matrix([[0, -tan(u1)]])
Mmat1 = diag(1, cos(u1))

# object 2: the plane
Kmat2 = zeros(2, 2)
Tmat2 = zeros(1, 2)
Mmat2 = diag(1, 1)

psi = symbols("psi", real=True)
omegax, omegay, omegaz, vx, vy = symbols("omegax omegay omegaz vx vy", real=True)

# Montana's eqs 16-19
Rpsi = Matrix([[cos(psi), -sin(psi)], [-sin(psi), -cos(psi)]])
K2_tilde = Rpsi * Kmat2 * Rpsi
Krel = Kmat1 + K2_tilde
v1gen = Krel.inv() * (Matrix([-omegay, omegax]) - K2_tilde * Matrix([vx, vy]))
du1 = simplify(Mmat1.inv() * v1gen)
v2gen = Rpsi * Krel.inv() * (Matrix([-omegay, omegax]) + Kmat1 * Matrix([vx, vy]))
du2 = simplify(Mmat2.inv() * v2gen)
dpsi = simplify(omegaz + (Tmat1 * Mmat1 * du1)[0] + (Tmat2 * Mmat2 * du2)[0])

# rolling only: no slip
du1 = du1.subs({vx: 0, vy: 0})
du2 = du2.subs({vx: 0, vy: 0})
dpsi = dpsi.subs({vx: 0, vy: 0})
rates = lambdify((u1, v1, u2, v2, psi, omegax, omegay, omegaz),
                 [du1[0], du1[1], du2[0], du2[1], dpsi], modules="numpy")

# %% [markdown]
# ## Q2.1
# With only omegax_t nonzero, what path do you expect the contact to take on the plane? Run
# the cell below and compare with the plot.
#
# ## Q2.2
# Then find angular velocities for which the contact traces a circle, and its diameter.

# %%
numsteps = 125
stepsize = 1
# Q2.1 was omegax_t = 0.1 alone: a straight line along -y. For Q2.2, a circle:
omegax_t = 0.0
omegay_t = 0.1
omegaz_t = 0.1

u1_t = v1_t = u2_t = v2_t = psi_t = 0.0
plotpts = np.zeros((numsteps, 3))
for i in range(numsteps):
    du1_t, dv1_t, du2_t, dv2_t, dpsi_t = rates(u1_t, v1_t, u2_t, v2_t, psi_t,
                                               omegax_t, omegay_t, omegaz_t)
    u1_t += stepsize * du1_t
    v1_t += stepsize * dv1_t
    u2_t += stepsize * du2_t
    v2_t += stepsize * dv2_t
    psi_t += stepsize * dpsi_t
    plotpts[i] = [u2_t, v2_t, 0.0]

plt.figure()
plt.plot(plotpts[:, 0], plotpts[:, 1], ".-")
plt.axis("equal")
plt.xlabel("u2")
plt.ylabel("v2")
plt.title(f"omega = ({omegax_t}, {omegay_t}, {omegaz_t})")
plt.show()
diameter = plotpts[:, 0].max() - plotpts[:, 0].min()
print("diameter:", diameter)

# %% [markdown]
# ## Q2.3
# Why is the path's shape for omegay = 0 different from the one for omegax = 0?

# %%
# For Q2.3: the straight line of Q2.1 again, beside the circle
omegax_t = 0.1
omegay_t = 0.0
omegaz_t = 0.0
u1_t = v1_t = u2_t = v2_t = psi_t = 0.0
line = np.zeros((numsteps, 2))
for i in range(numsteps):
    du1_t, dv1_t, du2_t, dv2_t, dpsi_t = rates(u1_t, v1_t, u2_t, v2_t, psi_t,
                                               omegax_t, omegay_t, omegaz_t)
    u1_t += stepsize * du1_t
    v1_t += stepsize * dv1_t
    u2_t += stepsize * du2_t
    v2_t += stepsize * dv2_t
    psi_t += stepsize * dpsi_t
    line[i] = [u2_t, v2_t]
plt.figure()
plt.plot(plotpts[:, 0], plotpts[:, 1], ".-", label="omega = (0, 0.1, 0.1)")
plt.plot(line[:, 0], line[:, 1], ".-", label="omega = (0.1, 0, 0)")
plt.axis("equal")
plt.legend()
plt.show()
