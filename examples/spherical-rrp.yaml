name: Spherical arm (RRP)
source: "Spong, Hutchinson & Vidyasagar, Robot Modeling and Control: the spherical (RRP) arm, without shoulder offset"
description: >-
  The arm of the spherical manipulator (the Stanford arm's first three joints, without
  its shoulder offset): the wrist centre is at o = (c1 s2 d3, s1 s2 d3, d1 + c2 d3), so
  det J_v = -d3^2 sin q2, singular at d3 = 0 and at q2 = 0, ±180 deg (the wrist centre on
  the axis of q1). d1 = 0.4 m is illustrative; d3 has no limits, so that d3 = 0 is in range.
convention: standard
angle_unit: deg
joints:
  - {name: q1, type: revolute, d: 0.4, alpha: -90}
  - {name: q2, type: revolute, alpha: 90}
  - {name: d3, type: prismatic}
