# New held-out problem (issue 22, session of 2026-12-25; written and registered before it was
# run, never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1, whose workspace axes lie in
# different decades (a 25 x 14 room: one wall across it with a 1.2 wide door near its upper
# end, start at the lower left, goal at the lower right).
name: heldout-wide-room-belief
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
  state_bounds: {lower: [0, 0, -1, -1], upper: [25, 14, 1, 1]}

initial:
  mean: [2, 2, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall_low: {box: {px: [12, 13], py: [0, 11.3]}}
  wall_high: {box: {px: [12, 13], py: [12.5, 14]}}
  goal: {box: {px: [21, 23], py: [1.5, 3.5]}}
formula: "(!wall_low & !wall_high) U goal"
