# Scale-free covariance tests (issue 25). x1 is never measured, sd 1e4 (variance 1e8); x2 is
# weakly sensed (W = 1, R = 1e-6), its variance falls slowly from 0.01 towards about 0.001
# (sd 0.0995 at step 1, 0.0711 at 100, 0.0353 at 1000, limit 0.0316; numpy).
# The target |x2| <= 0.08 needs sd < 0.0486, reached from about step 350 on: FEASIBLE.
# A test against the largest entry (1e8) stopped the covariance lower bound at step 1.
name: huge-beside-weak
system:
  states: [x1, x2]
  inputs: [u1, u2]
  A: [[1, 0], [0, 1]]
  B: [[1, 0], [0, 1]]
  C: [[0, 1]]
  disturbance: {diagonal: [0, 1.0e-6]}
  noise: {diagonal: [1]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1.0e8, 0.01]}
eps: 0.05
predicates:
  target: {box: {x2: [-0.08, 0.08]}}
formula: "F target"
