title: Homework 3, the planar 2R
questions:
  - id: J
    text: "The rows vx, vy of J at q = {q} degrees, with L1 = {L1} and L2 = {L2}"
    robot: planar-2r
    parameters: {L1: 1, L2: 0.5}
    q: [30, 45]
    unit: deg
    quantity: jacobian
    rows: [vx, vy]
    points: 2
  - id: s
    text: "Where is the arm singular for rows vx, vy? Angles in degrees."
    robot: planar-2r
    rows: [vx, vy]
    unit: deg
    quantity: singularities
