# Anytime suite, untuned. Active perception, two small goals in either order, a beacon between
# them off the direct line (at (5, 1)); both goals need sd below 0.170 in py. Checked with a
# numpy Kalman filter along straight legs (not with the solver): direct, hovering at a goal,
# sd 0.19-0.205; from a hover at the beacon in 15-20 steps, 0.140-0.162. (A first version,
# beacon at (4, 3), was out of reach by that check.)
name: anytime-ap-two-goals
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.0004 + 0.8 * (1 - exp(-((px - 5)^2 + (py - 1)^2) / 3))",
                     "0.0004 + 0.8 * (1 - exp(-((px - 5)^2 + (py - 1)^2) / 3))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -2, -2, -2], upper: [9, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.3, 0.3, 0.01, 0.01]}
eps: 0.05
predicates:
  goal1: {box: {px: [3.5, 4.5], py: [-0.28, 0.28]}}
  goal2: {box: {px: [5.5, 6.5], py: [-0.28, 0.28]}}
formula: "F goal1 & F goal2"
