student: Carol
answers:
  J_:                         # a misspelt id
    - [-0.983, -0.483]
    - [0.9954, 0.1294]
  s:
    - q2 = 0
