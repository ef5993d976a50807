# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Two targets on opposite sides of the room, each with deadline 20 steps: F[0,20] a & F[0,20] b.
# Each alone is reachable in time; both are not. Constant Gaussian noise: disturbance
# R = diag(2e-4, 2e-4, 5e-4, 5e-4), sensor W = diag(0.01, 0.01) on the positions.
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis (on the mean).
# Expected: INFEASIBLE. Hand argument: a chance atom needs its mean strictly inside its half-space
# (q * sd >= 0), so a visit of a needs mean px < 1.5 and a visit of b needs px > 10.5. One step moves
# the mean by 0.5 vx[k] + 0.125 ax[k] = 0.25 (vx[k] + vx[k+1]), so |dpx| <= 0.6 per step. From
# px = 6, the first target is >= 4.5 away and the second is then >= 9 further: >= 13.5 of travel in x,
# at least 23 steps > 20. Individually: rest-to-rest from (6,4) to a's centre (1,1.5) (longer axis 5)
# takes 6 + ceil(3.2 / 0.6) = 12 steps <= 20, and the chance margin q * sd <= 0.17 (position sd 0.1 at
# step 0, <= 0.072 afterwards) is far below the 0.5 half-width of the target; b likewise.
name: heldout3-two-targets-tight
description: >
  Visit two targets on opposite sides of the room, each by step 20: jointly impossible.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.5
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0002, 0.0002, 0.0005, 0.0005]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.8, -0.8], upper: [0.8, 0.8]}
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [12, 8, 1.2, 1.2]}

initial:
  mean: [6, 4, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0005, 0.0005]}

eps: 0.05

predicates:
  a: {box: {px: [0.5, 1.5], py: [1, 2]}}
  b: {box: {px: [10.5, 11.5], py: [6, 7]}}
formula: "F[0,20] a & F[0,20] b"

solver:
  time_limit: 30
