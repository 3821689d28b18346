import numpy as np
from scipy.spatial import ConvexHull
from WrenchUtils import Cartesmap, Rotz

mu = 0.5
fingers = np.array([[1.1, -0.9, -np.pi / 4],
                    [2.5, 1, np.pi / 2],
                    [-1.4, 1, np.pi / 2],
                    [-1.3, -0.7, -3 * np.pi / 4]])


def finger_wrenches(x, y, angle, mu):
    """A finger's two cone-edge wrenches (fx, fy, mz), as rows."""
    phi = np.arctan(mu)
    inward = Rotz(angle + np.pi)[:, 0]
    rows = []
    for f in (Rotz(phi) @ inward, Rotz(-phi) @ inward):
        w = Cartesmap(np.array([x, y, 0.0])) @ f
        rows.append([w[0], w[1], w[5]])
    return np.array(rows)


def ConvexSum(A, B):
    """Every sum of a row of A and a row of B."""
    return np.array([a + b for a in A for b in B])


sets = [finger_wrenches(*finger, mu) for finger in fingers]
csum12 = ConvexSum(sets[0], sets[1])
msumwrenches = ConvexSum(ConvexSum(csum12, sets[2]), sets[3])
hull = ConvexHull(msumwrenches)
msumleast = float(-hull.equations[:, 3].max()) if (hull.equations[:, 3] < 0).all() else 0.0
print("Minkowski least wrench:", msumleast)

