# New held-out problem (issue 14, written before any speed change and never run until the final
# measurement): a 2-D double integrator, dt 0.2, |a| <= 1, a horizontal wall across a 12 x 16
# workspace with a 1.2 wide slot near its left end; the start is at the lower right, the goal
# at the upper left, so the way leads diagonally to the slot and on through it.
name: heldout-slot-belief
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
  state_bounds: {lower: [0, 0, -1, -1], upper: [12, 16, 1, 1]}

initial:
  mean: [10.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall_left: {box: {px: [0, 3], py: [7.5, 9]}}
  wall_right: {box: {px: [4.2, 12], py: [7.5, 9]}}
  goal: {box: {px: [0.5, 2], py: [13, 14.5]}}
formula: "(!wall_left & !wall_right) U goal"
