# Translation of the stlpy benchmark scenario "ReachAvoid" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: ReachAvoid(goal_bounds, obstacle_bounds, T): not_at_obstacle.always(0, T) &
# at_goal.eventually(0, T), on DoubleIntegrator(2) (p += v, v += u), |u| <= 0.5, |v| <= 1,
# positions in [0, 10]^2 (stlpy's README example).
# Parameters: goal (7, 8, 8, 9), obstacle (3, 5, 4, 6) (xmin, xmax, ymin, ymax), T = 15, x0 = (1, 2, 0, 0).
# Version: belief: disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), position sensor variance 0.01, initial
# position variance 0.01, eps 0.05: position sd 0.1 at step 0, at most 0.07 after step 1.
name: stlpy-reach-avoid-belief
description: >
  Avoid the obstacle at every step up to 15 and reach the goal by step 15.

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
  mean: [1, 2, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  goal: {box: {px: [7, 8], py: [8, 9]}}
formula: "G[0,15] !obstacle & F[0,15] goal"

solver:
  time_limit: 30
