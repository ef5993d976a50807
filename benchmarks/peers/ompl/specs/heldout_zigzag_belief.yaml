# New held-out problem (issue 14, session h15c; written before any change to the search and
# never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1, two staggered walls across a
# 16 x 12 workspace, the first open at the top, the second at the bottom, so the way zigzags:
# up past the first, across, down under the second, to a goal at the lower right.
name: heldout-zigzag-belief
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
  state_bounds: {lower: [0, 0, -1, -1], upper: [16, 12, 1, 1]}

initial:
  mean: [2.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall_a: {box: {px: [5, 6], py: [0, 8.5]}}
  wall_b: {box: {px: [10, 11], py: [3.5, 12]}}
  goal: {box: {px: [13.5, 15], py: [1, 2.5]}}
formula: "(!wall_a & !wall_b) U goal"
