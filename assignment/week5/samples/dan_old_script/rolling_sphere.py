import matplotlib.pyplot as plt
import numpy as np
from sympy import Matrix, cos, diag, lambdify, simplify, sin, symbols, tan, zeros

R1, R2 = symbols("R1 R2", positive=True)
u1, v1, u2, v2 = symbols("u1 v1 u2 v2", real=True)

# object 1: the unit sphere
Kmat1 = diag(1, 1)
Tmat1 = Matrix([[0, tan(u2)]])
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

numsteps = 125
stepsize = 1
omegax_t = 0.0
omegay_t = 1.0
omegaz_t = 2.0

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

