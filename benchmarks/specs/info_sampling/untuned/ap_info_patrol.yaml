# Information-guided sampling, held out (written before the sampling change; never tuned on).
# Closed loop: patrol two small boxes forever; the measurement is good only near a beacon at
# (3, 6), between and above them, so each lap must pass by it.
name: ap-info-patrol
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 1.2 * (1 - exp(-((px - 3)^2 + (py - 6)^2) / 3))",
                     "0.001 + 1.2 * (1 - exp(-((px - 3)^2 + (py - 6)^2) / 3))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [7, 8, 2, 2]}
initial:
  mean: [3, 3, 0, 0]
  covariance: {diagonal: [0.2, 0.2, 0.01, 0.01]}
eps: 0.05
execution: {chance: closed_loop}
predicates:
  west: {box: {px: [0, 1.2], py: [1.4, 2.6]}}
  east: {box: {px: [4.8, 6], py: [1.4, 2.6]}}
formula: "G F west & G F east"
