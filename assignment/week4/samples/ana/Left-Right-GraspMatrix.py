# %% [markdown]
# ## Q1.1: two fingers, the linear mapping
#
# A block of width 2 is held by two point contacts with friction (mu = 0.5), finger 1 on the
# left at (-1, 0) and finger 2 on the right at (1, 0), their frames aligned with the body.
# Gtransp maps the finger forces (fx1, fy1, fx2, fy2) to the body wrench (fxb, fyb, mzb) and
# the internal force fint, here the mean of the two inward components. An external force of
# size fext pushes on the block in every direction theta; the fingers hold it still.

# %%
import matplotlib.pyplot as plt
import numpy as np

mu = 0.5
fext = 1.0
thetas = np.linspace(0, 2 * np.pi, 721)

Gtransp = np.array([[1, 0, 1, 0],
                    [0, 1, 0, 1],
                    [0, -1, 0, 1],
                    [0.5, 0, -0.5, 0]])
Ginv = np.linalg.inv(Gtransp)

# How large must fint be so that no finger slips, whatever theta?
fint = 1.12

plotpts = np.zeros((len(thetas), 4))
slipping = np.zeros(len(thetas), dtype=bool)
for i, theta in enumerate(thetas):
    fbody = np.array([-fext * np.cos(theta), -fext * np.sin(theta), 0, fint])
    f = Ginv @ fbody
    plotpts[i] = f
    slipping[i] = abs(f[1]) > mu * f[0] or abs(f[3]) > mu * -f[2]

plt.figure()
plt.plot(thetas, plotpts[:, 0], label="fx1")
plt.plot(thetas, plotpts[:, 2], label="fx2")
plt.plot(thetas[slipping], plotpts[slipping, 0], "rx", label="slips")
plt.xlabel("theta")
plt.legend()
plt.show()
fxmax = np.abs(plotpts[:, [0, 2]]).max()
print("slips anywhere:", slipping.any(), " largest X force:", fxmax)

# %% [markdown]
# ## Q1.2: Yoshikawa and Nagai's min rule
#
# Now the internal force is the smaller of the two inward components. It is one of two
# linear mappings: Gleft when the left finger pushes least, Gright when the right one does.

# %%
Gleft = np.array([[1, 0, 1, 0],
                  [0, 1, 0, 1],
                  [0, -1, 0, 1],
                  [1, 0, 0, 0]])
Gleftinv = np.linalg.inv(Gleft)
Gright = np.array([[1, 0, 1, 0],
                   [0, 1, 0, 1],
                   [0, -1, 0, 1],
                   [0, 0, -1, 0]])
Grightinv = np.linalg.inv(Gright)

fint = 1.0

plotpts = np.zeros((len(thetas), 4))
slipping = np.zeros(len(thetas), dtype=bool)
for i, theta in enumerate(thetas):
    fbody = np.array([-fext * np.cos(theta), -fext * np.sin(theta), 0, fint])
    f = Gleftinv @ fbody
    if -f[2] < f[0]:          # the right finger pushes least: its component is fint
        f = Grightinv @ fbody
    plotpts[i] = f
    slipping[i] = abs(f[1]) > mu * f[0] or abs(f[3]) > mu * -f[2]

plt.figure()
plt.plot(thetas, plotpts[:, 0], label="fx1")
plt.plot(thetas, plotpts[:, 2], label="fx2")
plt.plot(thetas[slipping], plotpts[slipping, 0], "rx", label="slips")
plt.xlabel("theta")
plt.legend()
plt.show()
fxmax = np.abs(plotpts[:, [0, 2]]).max()
print("slips anywhere:", slipping.any(), " largest X force:", fxmax)

# %% [markdown]
# ## Q1.3: why is the min rule preferable?

# %%
# Does the min rule hold the block with less? Try fint = 0.9 with it:
fint = 0.9
slipping = np.zeros(len(thetas), dtype=bool)
for i, theta in enumerate(thetas):
    fbody = np.array([-fext * np.cos(theta), -fext * np.sin(theta), 0, fint])
    f = Gleftinv @ fbody
    if -f[2] < f[0]:
        f = Grightinv @ fbody
    slipping[i] = abs(f[1]) > mu * f[0] or abs(f[3]) > mu * -f[2]
print("fint = 0.9 slips:", slipping.any())
