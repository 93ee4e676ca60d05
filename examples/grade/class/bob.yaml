student: Bob
answers:
  J:                          # transposed
    - [-0.983, 0.9954]
    - [-0.483, 0.1294]
  s: sin(q2) = 0
