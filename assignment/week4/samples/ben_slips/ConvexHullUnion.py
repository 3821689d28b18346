import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull
from sympy import Plane, Point3D
from WrenchUtils import Cartesmap, Rotz

vertices = np.array([[1, -1], [3, 1], [-3, 1], [-1, -1]])


def grasp_wrenches(frames, mu):
    """Each finger's two cone-edge wrenches (fx, fy, mz), finger after finger."""
    phi = mu
    wrenches = np.zeros((2 * len(frames), 3))
    for i, (x, y, angle) in enumerate(frames):
        inward = Rotz(angle + np.pi)[:, 0]
        fl = Rotz(phi) @ inward
        fr = Rotz(-phi) @ inward
        for k, f in enumerate((fl, fr)):
            w = Cartesmap(np.array([x, y, 0.0])) @ f
            wrenches[2 * i + k] = [w[0], w[1], w[5]]
    return wrenches


def least_wrench(wrenches):
    """The distance from the origin to the nearest facet, 0 if the hull misses it."""
    hull = ConvexHull(wrenches)
    if (hull.equations[:, 3] > 0).any():
        return 0.0
    hullwrenchmags = []
    for simplex in hull.simplices:
        facet = Plane(*(Point3D(*wrenches[k]) for k in simplex))
        hullwrenchmags.append(float(facet.distance(Point3D(0, 0, 0))))
    return min(hullwrenchmags)


n = 3
frames = np.array([[0, -1, -np.pi / 2],
                   [2, 0, -np.pi / 4],
                   [-2, 0, -3 * np.pi / 4]])
for mu in np.arange(0.5, 1.1, 0.01):
    if least_wrench(grasp_wrenches(frames, mu)) > 1e-9:
        break
leastmu = float(mu)
print("least mu:", leastmu)

n = 4
mu = 0.5
frames = np.array([[0, -1, -np.pi / 2],
                   [2, 0, -np.pi / 4],
                   [-2, 0, -3 * np.pi / 4],
                   [0, 1, np.pi / 2]])
wrenches = grasp_wrenches(frames, mu)
hull = ConvexHull(wrenches)
leastwrench = least_wrench(wrenches)
print("least wrench:", leastwrench)

fig = plt.figure()
ax = fig.add_subplot(projection="3d")
ax.add_collection3d(Poly3DCollection([wrenches[s] for s in hull.simplices], alpha=0.3))
ax.scatter(*wrenches.T)
ax.scatter(0, 0, 0, color="k")
ax.set_xlabel("fx")
ax.set_ylabel("fy")
ax.set_zlabel("mz")
plt.show()
