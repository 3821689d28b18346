# %% [markdown]
# ## Q1: the sphere's metric, curvature and torsion
#
# The sphere of radius R is c(u, v) = (R cos u cos v, -R cos u sin v, R sin u), with u in
# (-pi/2, pi/2). This script derives its curvature K (Montana's eq 15) from the unit tangents
# xu, yu and the outward normal zu. Finish it: derive the metric M and the torsion T as well.

# %%
from sympy import Matrix, Q, cos, diag, pprint, refine, simplify, sin, sqrt, symbols

R = symbols("R", positive=True)
u, v = symbols("u v", real=True)

fvec = Matrix([R * cos(u) * cos(v), -R * cos(u) * sin(v), R * sin(u)])
partialu = fvec.diff(u)
partialv = fvec.diff(v)

normpu = simplify(sqrt(partialu.dot(partialu)))
normpv = simplify(sqrt(partialv.dot(partialv)))
normpvpos = refine(normpv, Q.positive(cos(u)))   # cos u > 0 on the chart

xu = simplify(partialu / normpu)
yu = simplify(partialv / normpvpos)
zu = simplify(xu.cross(yu))                     # the outward normal

# the curvature: K = [xu yu]^T [zu_u/|c_u|  zu_v/|c_v|]
Ka0 = simplify(zu.diff(u) / normpu)
Ka1 = simplify(zu.diff(v) / normpvpos)
Ka = Matrix.hstack(Ka0, Ka1)
Kb0 = xu.T
Kb1 = yu.T
Kb = Matrix.vstack(Kb0, Kb1)
Kmat = simplify(Kb * Ka)
print("K =")
pprint(Kmat)

# %%
# the torsion: T = yu^T [xu_u/|c_u|  xu_v/|c_v|], and the metric M = diag(|c_u|, |c_v|)
# BEGIN SOLUTION
xuu = simplify(xu.diff(u))
xuv = simplify(xu.diff(v))
Tb = Matrix.hstack(xuu / normpu, xuv / normpvpos)
T = simplify(yu.T * Tb)
M = diag(normpu, normpvpos)
print("T =")
pprint(T)
print("M =")
pprint(M)
# END SOLUTION
# BEGIN STARTER
# xuu = ...
# xuv = ...
# Tb = ...
# T = ...
# M = ...
# END STARTER
