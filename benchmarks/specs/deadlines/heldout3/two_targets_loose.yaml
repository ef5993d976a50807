# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# two_targets_tight.yaml with loose deadlines: the same two targets on opposite sides of the room,
# each by step 40: F[0,40] a & F[0,40] b. Same constant Gaussian noise (R = diag(2e-4, 2e-4, 5e-4,
# 5e-4), W = diag(0.01, 0.01)).
# Dynamics: exact 2-D double integrator, dt = 0.5, |a| <= 0.8, |v| <= 1.2 per axis.
# Expected: FEASIBLE. Hand argument: a rest-to-rest straight move whose longer axis has length D takes
# 6 steps for D <= 1.8 plus one step per extra 0.6. (6,4) -> a's centre (1,1.5) [D 5, 12 steps] ->
# b's centre (11,6.5) [D 10, 6 + ceil(8.2 / 0.6) = 20 steps]: a at step 12, b at step 32 <= 40. No
# obstacles; the means stay inside the workspace; each visit is at a box centre, 0.5 from every face,
# well above the chance margin q * sd <= 0.17 (position sd 0.1 at step 0, <= 0.072 afterwards).
# (The joint lower bound from two_targets_tight.yaml is 23 steps.)
name: heldout3-two-targets-loose
description: >
  Visit two targets on opposite sides of the room, each by step 40.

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
formula: "F[0,40] a & F[0,40] b"

solver:
  time_limit: 30
