# Belief-LQR benchmark, held out (third; never tuned on): a 2-D double integrator (dt 0.2)
# with a smooth beacon field centred at (4, 4), variance 0.001 there and about 2 far away.
# Reach a box (sd below 0.5 / 1.645 = 0.30 needed in py) at (5.5, 2) without touching a wall,
# then stay clear of the wall. The direct LQR route settles at sd 0.33 in the box; an LQR route
# that hovers at the beacon first enters it at sd 0.16 (checked by hand-steering with SteerLqr,
# not by the search). Designed after the first two held-out cases turned out infeasible or
# nearly so for the search with either setting.
name: search-beacon-heldout2
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 2 * (1 - exp(-((px - 4)^2 + (py - 4)^2) / 6))",
                     "0.001 + 2 * (1 - exp(-((px - 4)^2 + (py - 4)^2) / 6))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [9, 7, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.25, 0.25, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [1.5, 2.5], py: [0.5, 2.5]}}
  target: {box: {px: [4.5, 6.5], py: [1.5, 2.5]}}
formula: "G !wall & F target"
