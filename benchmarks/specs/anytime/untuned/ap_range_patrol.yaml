# Anytime suite, untuned. Active perception in a loop: a capped quadratic range sensor around
# (5, 5); patrol two small boxes forever, avoiding a pillar.
name: anytime-ap-range-patrol
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["min(0.4, 0.0005 + 0.02 * ((px - 5)^2 + (py - 5)^2))",
                     "min(0.4, 0.0005 + 0.02 * ((px - 5)^2 + (py - 5)^2))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -2, -2], upper: [10, 10, 2, 2]}
initial:
  mean: [2, 2, 0, 0]
  covariance: {diagonal: [0.1, 0.1, 0.01, 0.01]}
eps: 0.05
predicates:
  pillar: {box: {px: [4.5, 5.5], py: [2, 3]}}
  a: {box: {px: [2.6, 3.4], py: [4.7, 5.3]}}
  b: {box: {px: [6.6, 7.4], py: [4.7, 5.3]}}
formula: "G !pillar & G F a & G F b"
