# Held-out variant of stlpy's "NarrowPassage" with other geometry and bounds (issue 27 item 6):
# written before the solver was run on it, never tuned on.
# stlpy: NarrowPassage(T): at_any_goal.eventually(0, T) & obstacle_avoidance.always(0, T), on
# DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2.
# Parameters: goals (8, 9, 7, 8), (0.5, 1.5, 8.5, 9.5), obstacles (3, 4.5, 0, 6.5), (5, 9.5, 3, 4), (3, 7, 7, 7.6), (6, 10, 5, 6.2), T = 20, x0 = (1, 1, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-narrow-passage-t20
description: >
  Reach one of the goals by step 20, through the narrow gaps between the obstacles.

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
  obstacle1: {box: {px: [3, 4.5], py: [0, 6.5]}}
  obstacle2: {box: {px: [5, 9.5], py: [3, 4]}}
  obstacle3: {box: {px: [3, 7], py: [7, 7.6]}}
  obstacle4: {box: {px: [6, 10], py: [5, 6.2]}}
  goal1: {box: {px: [8, 9], py: [7, 8]}}
  goal2: {box: {px: [0.5, 1.5], py: [8.5, 9.5]}}
formula: "G[0,20] (!obstacle1 & !obstacle2 & !obstacle3 & !obstacle4) & F[0,20] (goal1 | goal2)"

solver:
  time_limit: 30
