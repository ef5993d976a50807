# New held-out problem (issue 14, written before any speed change and never run until the final
# measurement): a 2-D double integrator, dt 0.2, |a| <= 1, a thick wall across a 14 x 15
# workspace pierced by a 0.8 wide, 3 long vertical corridor; the start is at the lower right,
# the goal at the upper left.
name: heldout-corridor-deterministic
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
  state_bounds: {lower: [0, 0, -1, -1], upper: [14, 15, 1, 1]}

initial:
  mean: [12.0, 1.5, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  block_west: {box: {px: [0, 7], py: [6, 9]}}
  block_east: {box: {px: [7.8, 14], py: [6, 9]}}
  goal: {box: {px: [1, 2.5], py: [12, 13.5]}}
formula: "(!block_west & !block_east) U goal"
