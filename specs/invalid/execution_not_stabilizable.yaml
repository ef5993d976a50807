# expect: execution: (A, B) is not stabilizable: the mode of A with eigenvalue 1.5 (|lambda| >= 1) cannot be moved by the inputs; closed-loop chances are undefined (use chance: mlo)
# closed_loop needs a stabilizing LQR
name: invalid-example
system:
  states: [x, v]
  inputs: [a]
  A: [[1, 0.1], [0, 1.5]]
  B: [[0.1], [0]]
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
