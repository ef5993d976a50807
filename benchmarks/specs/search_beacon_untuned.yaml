# Belief-LQR benchmark, held out: never tuned on (the belief-LQR defaults were set before it
# was first run). A 2-D double integrator (dt 0.25) with a smooth beacon field centred at
# (2, 6); visit a thin box at (8, 1), then a thin box at (1, 1), staying out of a wall.
name: search-beacon-untuned
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 0.3 * (1 - exp(-((px - 2)^2 + (py - 6)^2) / 6))",
                     "0.001 + 0.3 * (1 - exp(-((px - 2)^2 + (py - 6)^2) / 6))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}
initial:
  mean: [1, 4, 0, 0]
  covariance: {diagonal: [0.5, 0.5, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [4, 5], py: [0, 7]}}
  a: {box: {px: [7.5, 8.5], py: [0.7, 1.3]}}
  b: {box: {px: [0.5, 1.5], py: [0.7, 1.3]}}
formula: "G !wall & F (a & F b)"
