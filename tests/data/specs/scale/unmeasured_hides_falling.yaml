# Scale-free covariance tests (issue 25). x1 is never measured and has variance 1e12; x2 is
# measured with unit noise and no disturbance, so its variance falls as 1/(1+k) and tends to 0.
# The target |x2| <= 0.5 (eps 0.05 a face) needs sd < 0.304, reached from step 10 on: FEASIBLE.
# A convergence test against the largest entry (1e12) stopped the covariance lower bound at
# step 1 (sd 0.7071) and reported a false `infeasible` (proof covariance-lower-bound).
name: unmeasured-hides-falling
system:
  states: [x1, x2]
  inputs: [u1, u2]
  dt: 1
  A: [[1, 0], [0, 1]]
  B: [[1, 0], [0, 1]]
  C: [[0, 1]]
  disturbance: {diagonal: [0, 0]}
  noise: {diagonal: [1]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1.0e12, 1]}
eps: 0.05
predicates:
  target: {box: {x2: [-0.5, 0.5]}}
formula: "F target"
