# The 2-D closed-loop task of closed_loop_2d.yaml with state-dependent noise (a beacon at home):
# tests/simulate_closed_loop_test.cc flies it with W at the nominal mean, where S + D is exact.
# a planar double integrator visits a target and hovers at home forever, avoiding a wall.
name: closed-loop-2d-beacon
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.01 + 0.05 * (1 - exp(-((px - 1)^2 + (py - 1)^2) / 8))", "0.01 + 0.05 * (1 - exp(-((px - 1)^2 + (py - 1)^2) / 8))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}
initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  wall: {box: {px: [4, 5], py: [0, 6]}}
  target: {box: {px: [7, 9], py: [1, 3]}}
  home: {box: {px: [0, 2], py: [0, 2]}}
formula: "G !wall & F target & F G home"
execution: {chance: closed_loop}
solver: {time_limit: 30}
