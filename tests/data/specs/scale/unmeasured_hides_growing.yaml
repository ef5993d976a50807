# Scale-free covariance tests (issue 25). x1 is never measured (variance 1e12); x2 is certain
# at first and its variance grows towards 0.00995 (R = 1e-4, W = 1). `G target` (|x2| <= 0.1,
# eps 0.05 a face) needs S22 < 0.0037, which fails from step 39 on for every plan (constant
# noise): INFEASIBLE. A first-lap order test with a tolerance of 1e-12 times the largest entry
# (1e12) accepted a 2-step hover loop (tests/data/plans/scale_hover_loop.json) as valid.
name: unmeasured-hides-growing
system:
  states: [x1, x2]
  inputs: [u1, u2]
  A: [[1, 0], [0, 1]]
  B: [[1, 0], [0, 1]]
  C: [[0, 1]]
  disturbance: {diagonal: [0, 1.0e-4]}
  noise: {diagonal: [1]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1.0e12, 0]}
eps: 0.05
predicates:
  target: {box: {x2: [-0.1, 0.1]}}
formula: "G target"
