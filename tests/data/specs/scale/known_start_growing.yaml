# x2 of unmeasured_hides_growing.yaml alone (the group the decomposition solves): a measured
# state, known exactly at first (variance 0), whose variance grows towards 0.00995 (R = 1e-4,
# W = 1). `G target` (|x2| <= 0.1, eps 0.05 a face) needs S < 0.0037, which fails from step 39
# on for every plan (constant noise): INFEASIBLE, by the covariance lower bound indexed by the
# step. The bound's two recursions (from S0 and from 0) coincide here from step 0 on; a stop at
# their meeting left the bound at its step-1 value (sd 0.01) and the proof was lost.
name: known-start-growing
system:
  states: [x2]
  inputs: [u2]
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: {diagonal: [1.0e-4]}
  noise: {diagonal: [1]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10], upper: [10]}
initial:
  mean: [0]
  covariance: {diagonal: [0]}
eps: 0.05
predicates:
  target: {box: {x2: [-0.1, 0.1]}}
formula: "G target"
