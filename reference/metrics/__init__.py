"""Week 4: grasp metrics, computed from first principles.

- :mod:`~reference.metrics.grasp_matrix`  two point contacts holding a block: the grasp
  matrix and its inverse, the sweep of an external force over every direction, where
  friction is violated, and Yoshikawa and Nagai's min rule for the internal force
- :mod:`~reference.metrics.hulls`         friction cones, their wrenches, the union hull and
  the Minkowski-sum hull, and the least wrench (Ferrari and Canny)
- :mod:`~reference.metrics.trapezoid`     the course's trapezoid, where fingers can go on its
  sides, and a search for the placement with the largest least wrench
- :mod:`~reference.metrics.questions`     the course's questions Q1.1, Q1.2, Q2.1 and Q2.2
  (Q1.3 and Q2.3 are written)
"""
