# Anytime suite, untuned. OMPL-class narrow passage: one wall with a 1.1-wide gap low down,
# the goal high behind it; constant noise, sd 0.1.
name: anytime-np-offset-gap
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}
initial:
  mean: [1, 8, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  low: {box: {px: [5, 6], py: [0, 1.9]}}
  high: {box: {px: [5, 6], py: [3.0, 10]}}
  goal: {box: {px: [8, 9], py: [7.5, 8.5]}}
formula: "G (!low & !high) & F goal"
