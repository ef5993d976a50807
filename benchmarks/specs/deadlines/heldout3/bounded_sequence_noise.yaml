# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Bounded sequence: reach a (top-left) within 14 steps, then b (top-right) within 22 steps of that,
# then c (bottom-right) within 22 steps of that: F[0,14] (a & F[0,22] (b & F[0,22] c)).
# Constant Gaussian noise: disturbance R = diag(2e-4, 2e-4, 5e-4, 5e-4), sensor W = diag(0.01, 0.01)
# on the positions, initial position variance 0.01.
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis.
# Expected: FEASIBLE. Hand argument: a rest-to-rest straight move whose longer axis has length D takes
# 6 steps for D <= 1.8 plus one step per extra 0.6. (5,5) -> a's centre (1,9) [D 4, 10 steps <= 14]
# -> b's centre (9,9) [D 8, 6 + ceil(6.2 / 0.6) = 17 steps <= 22] -> c's centre (9,1) [D 8, 17 steps
# <= 22]. Each visit is at a box centre, 0.5 from every face; the chance margin q * sd is <= 0.17
# (position sd 0.1 at step 0, <= 0.072 afterwards, independent of the plan since the noise is
# constant). Not trivially loose: each leg needs at least ceil(dist / 0.6) steps (|dp| <= 0.6 a step),
# i.e. >= 6, >= 12, >= 12.
name: heldout3-bounded-sequence-noise
description: >
  Visit a, then b, then c, each within its own deadline after the previous visit.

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
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [10, 10, 1.2, 1.2]}

initial:
  mean: [5, 5, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0005, 0.0005]}

eps: 0.05

predicates:
  a: {box: {px: [0.5, 1.5], py: [8.5, 9.5]}}
  b: {box: {px: [8.5, 9.5], py: [8.5, 9.5]}}
  c: {box: {px: [8.5, 9.5], py: [0.5, 1.5]}}
formula: "F[0,14] (a & F[0,22] (b & F[0,22] c))"

solver:
  time_limit: 30
