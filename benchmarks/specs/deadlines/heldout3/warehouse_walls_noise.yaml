# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Belief version of warehouse_walls_det.yaml (same walls, goal, start, deadline 70): small constant
# Gaussian noise. Disturbance R = diag(2e-4, 2e-4, 5e-4, 5e-4), sensor W = diag(0.01, 0.01) on the
# positions, initial position variance 0.01.
# Dynamics: exact 2-D double integrator, dt = 0.5, |a| <= 0.8, |v| <= 1.2 per axis.
# Expected: FEASIBLE. Hand argument: the deterministic plan of warehouse_walls_det.yaml (axis-aligned
# rest-to-rest legs (1,1) -> (2,6.5) -> (5,6.5) -> (5,1.5) -> (8,1.5) -> (8,6.5) -> (11,6.75),
# 61 steps) keeps the mean at least 1 from every wall in one coordinate and 0.5 inside the goal. With
# constant noise the covariance does not depend on the plan: a 2x2 Kalman recursion per axis gives
# position sd 0.1 at step 0 and <= 0.072 afterwards, so the chance margin q * sd (q = 1.645 for
# eps 0.05) is <= 0.17, far below those clearances. 61 <= 70.
name: heldout3-warehouse-walls-noise
description: >
  Slalom over, under and over three walls touching the workspace edge and reach the goal by step 70,
  under constant Gaussian noise.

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
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0005, 0.0005]}

eps: 0.05

predicates:
  w1: {box: {px: [3, 4], py: [0, 5]}}
  w2: {box: {px: [6, 7], py: [3, 8]}}
  w3: {box: {px: [9, 10], py: [0, 5]}}
  goal: {box: {px: [10.5, 11.5], py: [6, 7.5]}}
formula: "G[0,70] (!w1 & !w2 & !w3) & F[0,70] goal"

solver:
  time_limit: 30
