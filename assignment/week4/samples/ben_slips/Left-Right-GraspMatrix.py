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

need = np.abs(plotpts[:, 1]) / mu - plotpts[:, 0]
fxmax = np.abs(plotpts[np.argmax(need), [0, 2]]).max()
print("slips anywhere:", slipping.any(), " largest X force:", fxmax)
plt.figure()
plt.plot(thetas, plotpts[:, 0], label="fx1")
plt.plot(thetas, plotpts[:, 2], label="fx2")
plt.plot(thetas[slipping], plotpts[slipping, 0], "rx", label="slips")
plt.xlabel("theta")
plt.legend()
plt.show()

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

fint = 1.12

plotpts = np.zeros((len(thetas), 4))
slipping = np.zeros(len(thetas), dtype=bool)
for i, theta in enumerate(thetas):
    fbody = np.array([-fext * np.cos(theta), -fext * np.sin(theta), 0, fint])
    f = Ginv @ fbody
    plotpts[i] = f
    slipping[i] = abs(f[1]) > mu * f[0] or abs(f[3]) > mu * -f[2]

fxmax = np.abs(plotpts[:, [0, 2]]).max()
print("slips anywhere:", slipping.any(), " largest X force:", fxmax)
plt.figure()
plt.plot(thetas, plotpts[:, 0], label="fx1")
plt.plot(thetas, plotpts[:, 2], label="fx2")
plt.plot(thetas[slipping], plotpts[slipping, 0], "rx", label="slips")
plt.xlabel("theta")
plt.legend()
plt.show()

