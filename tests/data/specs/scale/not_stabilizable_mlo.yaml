# MLO specs need not be stabilizable (spec-format.md, "Execution"). x1 is never measured
# (variance 1e12) and no input moves it (its mode, eigenvalue 1, is uncontrollable); x2, moved by u,
# has a sensor. Reach |x2 - 3| <= 0.5: FEASIBLE. The
# steering used to require a stabilizing DARE solution and ended in an internal error (exit 4).
name: not-stabilizable-mlo
system:
  states: [x1, x2]
  inputs: [u]
  A: [[1, 0], [0, 1]]
  B: [[0], [0.5]]
  C: [[0, 1]]
  disturbance: {diagonal: [0, 0.0001]}
  noise: {diagonal: [0.01]}
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10, -10], upper: [10, 10]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [1.0e12, 0.01]}
eps: 0.05
predicates:
  target: {box: {x2: [2.5, 3.5]}}
formula: "F G target"
