# Translation of the stlpy benchmark scenario "RandomMultitarget" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: RandomMultitarget(num_obstacles, num_groups, targets_per_group, T): obstacle avoidance
# always(0, T) & for every group, (one of its targets).eventually(0, T), on DoubleIntegrator(2),
# |u| <= 0.5, |v| <= 1, positions in [0, 10]^2. stlpy draws the boxes at random; here they are fixed.
# Parameters: 1 obstacle(s), 3 groups of 2 targets, T = 25, x0 = (1, 1, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-multi-target
description: >
  By step 25, visit at least one target of each of 3 groups; avoid the obstacles.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 1
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0, 0, 0, 0]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.5, -0.5], upper: [0.5, 0.5]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [10, 10, 1, 1]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  obstacle1: {box: {px: [4, 6], py: [4, 6]}}
  a1: {box: {px: [1, 2], py: [7, 8]}}
  a2: {box: {px: [8, 9], py: [1, 2]}}
  b1: {box: {px: [4.5, 5.5], py: [8, 9]}}
  b2: {box: {px: [8, 9], py: [4.5, 5.5]}}
  c1: {box: {px: [1, 2], py: [4.5, 5.5]}}
  c2: {box: {px: [7.5, 8.5], py: [7.5, 8.5]}}
formula: "G[0,25] (!obstacle1) & F[0,25] (a1 | a2) & F[0,25] (b1 | b2) & F[0,25] (c1 | c2)"

solver:
  time_limit: 30
