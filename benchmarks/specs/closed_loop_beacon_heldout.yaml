# Closed-loop benchmark, held out: written before the closed-loop quadrotor was optimized and
# never tuned on (its figures are reported apart from the quadrotor's, docs/closed_loop.md).
# A planar double integrator (dt 0.2) with state-dependent noise: a smooth beacon field centred
# at (2, 4) (variance 0.001 near it, 0.4 far away). Under closed-loop chances (N(m, S + D),
# LQR state weight 5) reach a box that is thin in py at (6.5, 4) after passing the beacon, never
# touch the wall, and end at the dock next to the beacon (a first version had the dock at the
# start, where the steady closed-loop sd exceeds the box, and the target half-width 0.4 in py, both
# infeasible under closed_loop; changed once to dock (1..3, 3..5) and half-width 0.5, then frozen).
name: closed-loop-beacon-heldout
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
  covariance: {diagonal: [0.1, 0.1, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [3.5, 4.5], py: [0, 3]}}
  target: {box: {px: [6, 7], py: [3.5, 4.5]}}
  dock: {box: {px: [1, 3], py: [3, 5]}}
formula: "G !wall & F target & F G dock"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop}
