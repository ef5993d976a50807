# A 1-D double integrator with a position sensor and constant noise, under closed-loop chances
# and explicit LQR weights. Shared by control_test (D against a Monte Carlo), io_plan_estimates_test
# (plan files with F and D, plot) and tests/python/test_api.py (solve, verify, plan attributes).
name: double-closed-loop
system:
  A: [[1, 0.5], [0, 1]]
  B: [[0.125], [0.5]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.001, 0.004]}
  noise: [[0.09]]
  input_bounds: {lower: [-2], upper: [2]}
  state_bounds: {lower: [-10, -5], upper: [10, 5]}
initial: {mean: [0, 0], covariance: {diagonal: [0.2, 0.05]}}
predicates:
  goal: {box: {x0: [3, 5]}}
formula: "F G goal"
execution: {state_weight: [[1, 0], [0, 0.5]], input_weight: 2, chance: closed_loop}
