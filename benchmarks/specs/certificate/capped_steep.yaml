# Statistical-certificate benchmark (issue 24), class 2: a capped, very steep channel on top of
# GPS, W = min(0.25, 0.0004 + 100 (px - 5)^2) on a range sensor of px. Written before the
# certificate was built and not tuned on it. A planar double integrator (dt 0.2), GPS on px and
# py (variance 0.09). The target is thin in px at px = 5 (half-width 0.25), so the plan must hover
# where the channel leaves its cap within 0.05 of the centre. Closed-loop chances on the
# expected noise.
name: cert-capped-steep
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.09", "0.09", "min(0.25, 0.0004 + 100 * (px - 5)^2)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [8, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [2, 3], py: [-1, 2]}}
  target: {box: {px: [4.75, 5.25], py: [2.5, 4]}}
  dock: {box: {px: [-0.5, 1.5], py: [-1, 1]}}
formula: "G !wall & F target & F G dock"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop, noise: expected}
