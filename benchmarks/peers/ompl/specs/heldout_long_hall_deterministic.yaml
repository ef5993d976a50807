# New held-out problem (issue 22, session of 2026-12-25; written and registered before it was
# run, never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1, whose workspace axes lie in
# different decades (a 36 x 7 hall: two partial walls from alternate sides, start at the
# west end, goal at the east end).
name: heldout-long-hall-deterministic
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # Vanishing noise: the belief limit of a deterministic system (means are the states).
  disturbance: {diagonal: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-10]}
  noise: {diagonal: [1.0e-8, 1.0e-8]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [36, 7, 1, 1]}

initial:
  mean: [1.5, 5.5, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  wall_a: {box: {px: [11, 12], py: [2.5, 7]}}
  wall_b: {box: {px: [23, 24], py: [0, 4.5]}}
  goal: {box: {px: [32, 34], py: [2.5, 4.5]}}
formula: "(!wall_a & !wall_b) U goal"
