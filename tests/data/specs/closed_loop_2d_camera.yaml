# A 2-D closed-loop task under a steep camera field (quartic in the distance to (6, 3), GPS
# variance 0.2 beyond about 0.5 from it): tests/search_noise_margin_test.cc solves it with and
# without the search's noise margin and flies both plans (the contract's S + D takes W at the
# nominal mean; the true state sees a larger W where the field has its minimum).
name: closed-loop-2d-camera
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0002, 0.0002, 0.0006, 0.0006]}
  noise: {diagonal: ["min(0.2, 0.0009 + 3 * ((px - 6)^2 + (py - 3)^2)^2)",
                     "min(0.2, 0.0009 + 3 * ((px - 6)^2 + (py - 3)^2)^2)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [9, 6, 2, 2]}
initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  inspect: {box: {px: [5.65, 6.35], py: [2.65, 3.35]}}
  home: {box: {px: [0, 2], py: [0, 2.5]}}
formula: "F inspect & F G home"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop}
