# Advice that is true (issue 25). The target x < -1e-10 lies outside the state bounds [0, 10]
# except within the verifier's tolerance on the bounds (1e-9 (1 + |bound|)); x starts certain
# (covariance 0, no disturbance). BMC's exact encoding has no path at any bound, the emptiness
# check (with the verifier's tolerances) has a run: `unknown`, and the advice must not be
# "raise --max-bound".
name: only-within-tolerance
system:
  states: [x]
  inputs: [u]
  A: [[1]]
  B: [[1]]
  C: [[1]]
  disturbance: [[0]]
  noise: [[1]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [0], upper: [10]}
initial:
  mean: [0]
  covariance: [[0]]
eps: 0.05
predicates:
  target: {h: [1], a: -1.0e-10}
formula: "F target"
solver:
  time_limit: 10
