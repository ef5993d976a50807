# Information-guided sampling, held out (written before the sampling change; never tuned on).
# Position x is measured well everywhere; position y only near the strip px = 6 (a line
# sensor), variance 0.002 there, 3 far away. The goal (a thin band in py near px = 1) needs
# py's sd below 0.3 / 1.645, so the robot must cross to the strip and come back.
name: ap-info-strip
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.01", "0.002 + 3 * (1 - exp(-(px - 6)^2 / 2))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [8, 7, 2, 2]}
initial:
  mean: [0.5, 1, 0, 0]
  covariance: {diagonal: [0.1, 0.5, 0.01, 0.01]}
eps: 0.05
predicates:
  band: {box: {px: [0.5, 2], py: [4.7, 5.3]}}
formula: "F band"
