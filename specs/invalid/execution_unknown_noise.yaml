# expect: execution.noise: unknown noise 'true_state' (expected: nominal, expected)
# noise must be nominal or expected
name: invalid-example
system:
  states: [x, v]
  inputs: [a]
  A: [[1, 0.1], [0, 1]]
  B: [[0.005], [0.1]]
  C: [[1, 0]]
  disturbance: {diagonal: [0.0001, 0.0001]}
  noise: [[0.01]]
  input_bounds: {lower: [-1], upper: [1]}
  state_bounds: {lower: [-10, -2], upper: [10, 2]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {x: [4, 5]}}
  slow: {h: [0, 1], a: 0.5}
formula: "F goal & G slow"
execution:
  chance: closed_loop
  noise: true_state
