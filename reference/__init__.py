"""The course's physics, computed from first principles: one subpackage per topic.

- :mod:`reference.grasp`    grasp stiffness (Cutkosky & Kao 1989, Example 2; Kim's finger count)
- :mod:`reference.metrics`  grasp metrics: the grasp matrix and the internal force, friction
  cones and the least wrench
- :mod:`reference.rolling`  rolling contact (Montana 1988): surface geometry and kinematics

The grader never imports these modules by name: each assignment.toml says which function
answers which question.
"""
