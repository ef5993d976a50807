# Statistical-certificate benchmark (issue 24), class 1: a steep, uncapped range channel on top of
# GPS. Written before the certificate was built and not tuned on it. A planar double integrator
# (dt 0.2); GPS on px and py (variance 0.25) and a range sensor on py whose variance grows
# steeply and without a cap away from py = 4 (0.0004 + 4 (py - 4)^2). The target is thin in py
# at py = 4 (half-width 0.25: GPS alone leaves a closed-loop sd near 0.2, too much), so a plan
# must use the range channel where its slope is steep. Closed-loop chances on the expected noise.
name: cert-steep-range
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.25", "0.25", "0.0004 + 4 * (py - 4)^2"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [8, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [2.5, 3.5], py: [-1, 2.5]}}
  target: {box: {px: [5, 6.5], py: [3.75, 4.25]}}
  dock: {box: {px: [-0.5, 1.5], py: [-1, 1]}}
formula: "G !wall & F target & F G dock"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop, noise: expected}
