student: Alice
answers:
  J:
    - ["-L1*sin(q1) - L2*sin(q1+q2)", "-L2*sin(q1+q2)"]
    - ["L1*cos(q1) + L2*cos(q1+q2)", "L2*cos(q1+q2)"]
  s:
    - q2 = 0
    - q2 = 180
