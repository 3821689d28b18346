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

# the torsion: T = yu^T [xu_u/|c_u|  xu_v/|c_v|], and the metric M = diag(|c_u|, |c_v|)
xuu = simplify(xu.diff(v))
xuv = simplify(xu.diff(v))
Tb = Matrix.hstack(xuu / normpu, xuv / normpvpos)
T = simplify(yu.T * Tb)
M = diag(normpu, normpvpos)
print("T =")
pprint(T)
print("M =")
pprint(M)
