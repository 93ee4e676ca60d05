# Homework: the lecture's 2-link arm, the SCARA and a spherical wrist.
# The answers below are the key (run `jaccli grade examples/grade/assignment.yaml` to
# self-check it); students hand in a file with `answers:` only (see student.yaml).
title: Jacobians, singularities, Euler angles and statics
rtol: 1.0e-3
atol: 1.0e-3
questions:
  - id: T
    text: Forward kinematics of the 2-link arm (L1 = 1, L2 = 0.5) at q = (30°, 45°).
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: fk
    points: 2
  - id: J
    text: The 6×2 Jacobian in base axes, as a formula in L1, L2, q1, q2.
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: jacobian
    points: 2
  - id: J_tool
    text: Rows vx, vy, wz of the Jacobian in tool axes, at q = (30°, 45°).
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: jacobian
    frame: tool
    task: planar
  - id: det
    text: det J_v (rows vx, vy) as a formula.
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    quantity: det
    rows: vx,vy
  - id: stretched
    text: Is the arm singular at q = (30°, 0°)?
    robot: planar-2r
    q: [30, 0]
    unit: deg
    quantity: singular
    rows: [vx, vy]
  - id: singular_2r
    text: Where is the 2-link arm singular (rows vx, vy)?
    robot: planar-2r
    quantity: singularities
    rows: vx,vy
  - id: singular_scara
    text: Where is the SCARA singular (rows vx, vy, vz, wz)?
    robot: scara
    quantity: singularities
    rows: vx,vy,vz,wz
  - id: T_scara
    text: Forward kinematics of the SCARA at q = (30°, 60°, 0.1 m, 10°).
    robot: scara
    q: [30, 60, 0.1, 10]
    unit: deg
    quantity: fk
  - id: euler_wrist
    text: Z-Y-Z Euler angles (degrees) of the wrist's tool at q = (30°, 50°, -20°).
    robot: wrist.yaml
    q: [30, 50, -20]
    unit: deg
    quantity: euler_zyz
  - id: euler_2r
    text: Z-Y-Z Euler angles (degrees) of the 2-link arm's tool at q = (30°, 45°).
    robot: planar-2r
    q: [30, 45]
    unit: deg
    quantity: euler_zyz
  - id: tau
    text: Joint torques balancing the tool force F = (2, -1) N given in tool axes (L1 = 1, L2 = 0.5).
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: tau
    wrench: [2, -1, 0, 0, 0, 0]
    wrench_frame: tool
  - id: qdot
    text: Joint rates that move the tool at v = (-1, 0) m/s (rows vx, vy).
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: qdot
    rows: vx,vy
    twist: [-1, 0]
  - id: twist
    text: The tool twist [v; w] in base axes for qdot = (1, 2) rad/s.
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: twist
    qdot: [1, 2]
  - id: ik_2r
    text: Joint angles (rad) that put the 2-link arm's tool at x = 1.2, y = 0.6 (either elbow).
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    xyz: [1.2, 0.6, 0]            # the target; T, or xyz with rpy/zyz/quat, or q (the pose fk(q))
    rows: vx,vy
    quantity: ik
answers:
  # the lecture's closed forms, L1 = 1, L2 = 0.5, q1 = 30°, q12 = 75°
  T: [[cos(75deg), -sin(75deg), 0, cos(30deg) + 0.5*cos(75deg)],
      [sin(75deg), cos(75deg), 0, sin(30deg) + 0.5*sin(75deg)],
      [0, 0, 1, 0],
      [0, 0, 0, 1]]
  J: [[-L1*sin(q1) - L2*sin(q1+q2), -L2*sin(q1+q2)],
      [L1*cos(q1) + L2*cos(q1+q2), L2*cos(q1+q2)],
      [0, 0], [0, 0], [0, 0], [1, 1]]
  J_tool: [[sin(45deg), 0], [cos(45deg) + 0.5, 0.5], [1, 1]]
  det: L1*L2*sin(q2)
  stretched: true
  singular_2r: [q2 = 0, q2 = pi]
  singular_scara: sin(q2) = 0
  T_scara: [[cos(80deg), sin(80deg), 0, 0.425*cos(30deg) + 0.375*cos(90deg)],
            [sin(80deg), -cos(80deg), 0, 0.425*sin(30deg) + 0.375*sin(90deg)],
            [0, 0, -1, -0.2],
            [0, 0, 0, 1]]
  euler_wrist: [30, 50, -20]
  euler_2r: [0, 0, 75]
  tau: [2*sin(45deg) - (cos(45deg) + 0.5), -0.5]
  qdot: [-cos(75deg)/sin(45deg), (cos(30deg) + 0.5*cos(75deg))/(0.5*sin(45deg))]
  twist: [-sin(30deg) - 1.5*sin(75deg), cos(30deg) + 1.5*cos(75deg), 0, 0, 0, 3]
  # cos q2 = (x² + y² - L1² - L2²) / (2 L1 L2) = 0.55; elbow down
  ik_2r: ["atan2(0.6, 1.2) - atan2(0.5*sin(acos(0.55)), 1 + 0.5*0.55)", acos(0.55)]
