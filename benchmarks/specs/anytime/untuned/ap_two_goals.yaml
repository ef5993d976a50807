# Anytime suite, untuned. Active perception, two small goals in either order, a beacon between
# them off the direct line (at (4, 3)); both goals need sd below about 0.15 in py.
name: anytime-ap-two-goals
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.0004 + 0.8 * (1 - exp(-((px - 4)^2 + (py - 3)^2) / 6))",
                     "0.0004 + 0.8 * (1 - exp(-((px - 4)^2 + (py - 3)^2) / 6))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -2, -2, -2], upper: [9, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.3, 0.3, 0.01, 0.01]}
eps: 0.05
predicates:
  goal1: {box: {px: [2.5, 3.5], py: [-0.25, 0.25]}}
  goal2: {box: {px: [6.5, 7.5], py: [-0.25, 0.25]}}
formula: "F goal1 & F goal2"
