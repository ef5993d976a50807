# Held-out problem (issue 14, never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1,
# a long wall between the start and the goal; the way round is past either end.
name: heldout-wall-belief
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # The example suite's constant noise.
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [15, 15, 1, 1]}

initial:
  mean: [7.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall: {box: {px: [2.5, 12], py: [7, 8]}}
  goal: {box: {px: [6.5, 8], py: [12, 13.5]}}
formula: "!wall U goal"
