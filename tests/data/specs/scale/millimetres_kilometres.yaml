# Scale-free covariance tests (issue 25). Both states measured: x1 in millimetres at its
# steady state (variance 618034 mm^2, R = W = 1e6), x2 in kilometres (variance 1e-10 km^2,
# R = 1e-20, W = 1e-8), falling slowly: sd 9.95e-6 at step 1, 7.07e-6 at 100, 1.80e-6 at
# 3000 (numpy). The target |x2| <= 8e-6 km needs sd < 4.86e-6, reached from about step 320
# on: FEASIBLE. A test against the largest entry stopped the covariance lower bound at step 1.
name: millimetres-kilometres
system:
  states: [x1, x2]
  inputs: [u1, u2]
  A: [[1, 0], [0, 1]]
  B: [[1000, 0], [0, 1.0e-3]]
  C: [[1, 0], [0, 1]]
  disturbance: {diagonal: [1.0e6, 1.0e-20]}
  noise: {diagonal: [1.0e6, 1.0e-8]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-10000, -0.01], upper: [10000, 0.01]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [618033.9887498948, 1.0e-10]}
eps: 0.05
predicates:
  target: {box: {x2: [-8.0e-6, 8.0e-6]}}
formula: "F target"
