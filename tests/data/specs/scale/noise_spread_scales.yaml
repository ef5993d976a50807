# Scale-free definiteness (issue 25): W = diag(10000, 1e-9) is positive definite; a test of
# the smallest eigenvalue against the largest entry rejected it. Valid, and FEASIBLE (reach a
# box in x1 that the coarse sensor allows).
name: noise-spread-scales
system:
  states: [x1, x2]
  inputs: [u1, u2]
  A: [[1, 0], [0, 1]]
  B: [[1, 0], [0, 1]]
  C: [[1, 0], [0, 1]]
  disturbance: {diagonal: [0, 0]}
  noise: {diagonal: [10000, 1.0e-9]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [0.01, 0.01]}
eps: 0.05
predicates:
  target: {box: {x1: [2, 3], x2: [-0.01, 0.01]}}
formula: "F target"
