# %% [markdown]
# ## Q2: the quality of a grasp of the trapezoid
#
# The trapezoid has the vertices (1, -1), (3, 1), (-3, 1), (-1, -1). Each finger is a frame
# (x, y, angle of the side's outward normal) and pushes inwards within its friction cone of
# half-angle phi = atan(mu). The cone's edges fl, fr give each finger two unit wrenches
# (fx, fy, mz); the grasp resists every wrench when the origin is inside their convex hull,
# and its least wrench is the distance from the origin to the nearest facet.

# %%
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial import ConvexHull
from sympy import Plane, Point3D
from WrenchUtils import Cartesmap, Rotz

vertices = np.array([[1, -1], [3, 1], [-3, 1], [-1, -1]])


def grasp_wrenches(frames, mu):
    """Each finger's two cone-edge wrenches (fx, fy, mz), finger after finger."""
    phi = np.arctan(mu)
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


# %% [markdown]
# ## Q2.1: three fingers at the midpoints of the bottom and the slanted sides

# %%
n = 3
frames = np.array([[0, -1, -np.pi / 2],
                   [2, 0, -np.pi / 4],
                   [-2, 0, -3 * np.pi / 4]])
# BEGIN STARTER
mu = 0.5
print("least wrench:", least_wrench(grasp_wrenches(frames, mu)))
# END STARTER
# BEGIN SOLUTION
for mu in np.arange(0.9, 1.1, 0.01):
    if least_wrench(grasp_wrenches(frames, mu)) > 1e-9:
        break
leastmu = float(mu)
print("least mu:", leastmu)
# END SOLUTION

# %% [markdown]
# What does that least mu mean?
# BEGIN SOLUTION
# All three fingers push upwards, and only a cone wider than 45 degrees (mu > tan 45 = 1)
# reaches a downward force: below it some wrenches cannot be resisted at all; above it the
# origin is inside the hull and the grasp is force closure.
# END SOLUTION

# %% [markdown]
# ## Q2.2: four fingers, mu = 0.5, anywhere on the sides

# %%
n = 4
mu = 0.5
# BEGIN STARTER
frames = np.array([[0, -1, -np.pi / 2],
                   [2, 0, -np.pi / 4],
                   [-2, 0, -3 * np.pi / 4],
                   [0, 1, np.pi / 2]])
# END STARTER
# BEGIN SOLUTION
frames = np.array([[1.1, -0.9, -np.pi / 4],
                   [2.5, 1, np.pi / 2],
                   [-1.4, 1, np.pi / 2],
                   [-1.3, -0.7, -3 * np.pi / 4]])
# END SOLUTION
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
