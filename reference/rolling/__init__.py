"""Week 5: rolling contact, computed from first principles.

Montana (1988), "The kinematics of contact and grasp", IJRR 7(3).  The modules follow the
paper's steps:

- :mod:`~reference.rolling.surfaces`    a surface chart's frame, metric M, curvature K and
  torsion T (section 2; eq 15 for the sphere), with optional injected mistakes
- :mod:`~reference.rolling.kinematics`  the contact equations (eqs 16-20 without slip), their
  compiled float form and a fixed-step RK4 integrator
- :mod:`~reference.rolling.rigid`       the same motion for a sphere on the plane, followed as
  a rigid body, with no chart in its state, so it passes through the sphere's poles
- :mod:`~reference.rolling.paths`       is a sampled plane path a point, a line or a circle?
- :mod:`~reference.rolling.questions`   the course's questions Q1 and Q2.2 (Q2.1 and Q2.3 are
  written)

Symbols are derived with assumptions (R > 0, u and v real, cos u > 0 on the sphere's chart)
and handed out plain, as the course's script writes them: ``R``, ``u``, ``v``.
"""
