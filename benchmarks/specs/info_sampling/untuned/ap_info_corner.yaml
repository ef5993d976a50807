# Information-guided sampling, held out (written before the sampling change; never tuned on).
# A 2-D double integrator (dt 0.2) with a rational beacon field centred at (8, 1): variance
# 0.001 there, about 1.5 far away. The goal box near (2, 5.5) needs sd below 0.4 / 1.645 in
# both axes; the direct route arrives with sd about 0.4, so the robot must first fly to the
# beacon corner, then to the goal, avoiding a block in the middle.
name: ap-info-corner
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 1.5 * ((px - 8)^2 + (py - 1)^2) / ((px - 8)^2 + (py - 1)^2 + 4)",
                     "0.001 + 1.5 * ((px - 8)^2 + (py - 1)^2) / ((px - 8)^2 + (py - 1)^2 + 4)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [9.5, 7, 2, 2]}
initial:
  mean: [0.5, 3, 0, 0]
  covariance: {diagonal: [0.3, 0.3, 0.01, 0.01]}
eps: 0.05
predicates:
  block: {box: {px: [4, 5], py: [2.5, 4.5]}}
  goal: {box: {px: [1.6, 2.4], py: [5.1, 5.9]}}
formula: "G !block & F goal"
