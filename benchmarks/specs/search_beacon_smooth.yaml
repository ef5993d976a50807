# Belief-LQR benchmark (tuned on): a 2-D double integrator with a smooth (Gaussian-shaped)
# beacon field: the position variance is 0.0004 at the beacon (5, 1.5) and rises smoothly to
# about 0.5 far from it. No min() clipping, so dW/dm is smooth everywhere. The target box is
# thin in py (sd below 0.3 / 1.645 = 0.18 needed): on the direct route (py = 0) the deviation
# settles near 0.19, so the plan must pass near the beacon first (active perception).
name: search-beacon-smooth
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.0004 + 0.5 * (1 - exp(-((px - 5)^2 + (py - 1.5)^2) / 6))",
                     "0.0004 + 0.5 * (1 - exp(-((px - 5)^2 + (py - 1.5)^2) / 6))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [10, 5, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [1, 1, 0.01, 0.01]}
eps: 0.05
predicates:
  target: {box: {px: [6.5, 8], py: [-0.3, 0.3]}}
formula: "F target"
