# Translation of the stlpy benchmark scenario "EitherOr" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: EitherOr(goal, target_one, target_two, obstacle, T_dwell, T): at_either_target.eventually(0,
# T - T_dwell) with at_target_i = inside(target_i).always(0, T_dwell), & not_at_obstacle.always(0, T)
# & at_goal.eventually(0, T), on DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2.
# Parameters: goal (7, 8, 8, 9), target_one (1, 2, 6, 7), target_two (7, 8, 4.5, 5.5), obstacle (3, 5, 4, 6), T = 20, T_dwell = 5,
# x0 = (2, 2, 0, 0).
# Version: belief: disturbance diag(1e-4, 1e-4, 4e-4, 4e-4), position sensor variance 0.01, initial
# position variance 0.01, eps 0.05: position sd 0.1 at step 0, at most 0.07 after step 1.
name: stlpy-either-or-belief
description: >
  Stay 5 steps in target1 or in target2 (starting by step 15), avoid the obstacle up to step 20, and reach the goal by step 20.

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
  mean: [2, 2, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  target1: {box: {px: [1, 2], py: [6, 7]}}
  target2: {box: {px: [7, 8], py: [4.5, 5.5]}}
  goal: {box: {px: [7, 8], py: [8, 9]}}
formula: "F[0,15] (G[0,5] target1 | G[0,5] target2) & G[0,20] !obstacle & F[0,20] goal"

solver:
  time_limit: 30
