# Held-out variant of stlpy's "RandomMultitarget" with other geometry and bounds (issue 27 item 6):
# written before the solver was run on it, never tuned on.
# stlpy: RandomMultitarget(num_obstacles, num_groups, targets_per_group, T): obstacle avoidance
# always(0, T) & for every group, (one of its targets).eventually(0, T), on DoubleIntegrator(2),
# |u| <= 0.5, |v| <= 1, positions in [0, 10]^2. stlpy draws the boxes at random; here they are fixed.
# Parameters: 2 obstacle(s), 4 groups of 2 targets, T = 35, x0 = (1, 1, 0, 0).
# Version: belief: disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), position sensor variance 0.01, initial
# position variance 0.01, eps 0.05: position sd 0.1 at step 0, at most 0.07 after step 1.
name: stlpy-multi-target-4groups-belief
description: >
  By step 35, visit at least one target of each of 4 groups; avoid the obstacles.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 1
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.5, -0.5], upper: [0.5, 0.5]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [10, 10, 1, 1]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle1: {box: {px: [3, 4], py: [3, 7]}}
  obstacle2: {box: {px: [6, 7], py: [3, 7]}}
  a1: {box: {px: [1, 2], py: [8, 9]}}
  a2: {box: {px: [8, 9], py: [8, 9]}}
  b1: {box: {px: [4.5, 5.5], py: [4.5, 5.5]}}
  b2: {box: {px: [8.5, 9.5], py: [0.5, 1.5]}}
  c1: {box: {px: [4.5, 5.5], py: [0.5, 1.5]}}
  c2: {box: {px: [0.5, 1.5], py: [4.5, 5.5]}}
  d1: {box: {px: [7.5, 8.5], py: [4.5, 5.5]}}
  d2: {box: {px: [4.5, 5.5], py: [8.5, 9.5]}}
formula: "G[0,35] (!obstacle1 & !obstacle2) & F[0,35] (a1 | a2) & F[0,35] (b1 | b2) & F[0,35] (c1 | c2) & F[0,35] (d1 | d2)"

solver:
  time_limit: 30
