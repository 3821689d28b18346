# %% [markdown]
# ## Q2.3 (optional): the Minkowski-sum hull
#
# The union hull bounds the sum of the fingers' forces; the Minkowski sum of the fingers'
# wrench sets bounds each finger's force instead. Build it for the same four fingers and
# compare its least wrench with the union hull's: what differs, and why?

# %%
import numpy as np
from scipy.spatial import ConvexHull
from WrenchUtils import Cartesmap, Rotz

mu = 0.5
# your four fingers of Q2.2, as (x, y, angle of the outward normal)
fingers = np.array([[0, -1, -np.pi / 2],
                    [2, 0, -np.pi / 4],
                    [-2, 0, -3 * np.pi / 4],
                    [0, 1, np.pi / 2]])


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
# BEGIN SOLUTION
msumleast = float(-hull.equations[:, 3].max()) if (hull.equations[:, 3] < 0).all() else 0.0
print("Minkowski least wrench:", msumleast)
# END SOLUTION

# %% [markdown]
# ## Q2.3: what differs?
# BEGIN SOLUTION
# The Minkowski sum bounds each finger's force by 1 instead of the fingers' sum, so its hull
# is larger and its least wrench bigger; it costs 3^n points to build where the union hull
# has 2n.
# END SOLUTION
