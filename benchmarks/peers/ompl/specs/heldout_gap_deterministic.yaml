# Held-out problem (issue 14, never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1,
# crossing a wall across the whole workspace through a 1.0 wide gap, to a goal behind it.
name: heldout-gap-deterministic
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
  state_bounds: {lower: [0, 0, -1, -1], upper: [20, 10, 1, 1]}

initial:
  mean: [1.0, 5.0, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  wall_low: {box: {px: [9, 11], py: [0, 6.5]}}
  wall_high: {box: {px: [9, 11], py: [7.5, 10]}}
  goal: {box: {px: [17, 18.5], py: [2, 3.5]}}
formula: "(!wall_low & !wall_high) U goal"
