# Belief-LQR benchmark, held out (second; written after search_beacon_untuned.yaml turned out
# infeasible for both settings, and never tuned on): a 2-D double integrator (dt 0.2) with a
# smooth beacon field centred at (2, 4). Reach a box that is thin in py (sd below
# 0.3 / 1.645 = 0.18 needed) at (6.5, 4) without touching a wall; the direct route settles near
# sd 0.21, so the plan must pass the beacon first.
name: search-beacon-heldout
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 0.4 * (1 - exp(-((px - 2)^2 + (py - 4)^2) / 3))",
                     "0.001 + 0.4 * (1 - exp(-((px - 2)^2 + (py - 4)^2) / 3))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [9, 7, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [1, 1, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [3.5, 4.5], py: [0, 3]}}
  target: {box: {px: [6, 7], py: [3.7, 4.3]}}
formula: "G !wall & F target"
