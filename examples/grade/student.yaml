# A submission for assignment.yaml: some answers right, some wrong, some right in
# another form (the other Euler solution, the singular Euler case, a condition
# written differently). `jaccli grade examples/grade/assignment.yaml examples/grade/student.yaml`
student: A. Student
answers:
  T: [[0.2588, -0.9659, 0, 0.9954],     # right, rounded to 4 decimals
      [0.9659, 0.2588, 0, 0.9830],
      [0, 0, 1, 0],
      [0, 0, 0, 1]]
  J: [[-L1*sin(q1) - L2*sin(q1+q2), -L2*sin(q1+q2)],     # wrong: c1 and c12 swapped in row vy
      [L1*cos(q1+q2) + L2*cos(q1), L2*cos(q1+q2)],
      [0, 0], [0, 0], [0, 0], [1, 1]]
  J_tool: [[0.7071, 0], [1.2071, 0.5]]  # wrong shape: the wz row is missing
  det: -L1*L2*sin(q2)                   # wrong sign
  stretched: true
  singular_2r: [q2 = 0]                 # incomplete: q2 = pi is singular too
  singular_scara: q2 = 0 or q2 = 180deg # right, written differently from the key
  T_scara: [[0.1736, 0.9848, 0, 0.3681],
            [0.9848, -0.1736, 0, 0.5875],
            [0, 0, -1, -0.2],
            [0, 0, 0, 1]]
  euler_wrist: [210, -50, 160]          # right: the other Euler solution
  euler_2r: [390, 0, 45]                # right: at theta = 0 only phi + psi = 75 (mod 360) counts
  tau: [0.2071, -0.5]
  qdot: [-0.366, 2.816]
  # twist: not answered
  ik_2r: [0.7802, -0.9884]              # right: the other elbow
