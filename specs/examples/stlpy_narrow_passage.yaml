# Translation of the stlpy benchmark scenario "NarrowPassage" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: NarrowPassage(T): at_any_goal.eventually(0, T) & obstacle_avoidance.always(0, T), on
# DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2.
# Parameters: goals (7, 8, 8, 9), (9.5, 10.5, 1, 2), obstacles (2, 5, 4, 6), (5.5, 9, 3.8, 5.7), (4.6, 8, 0.5, 3.5), (2.2, 4.4, 6.4, 11), T = 25, x0 = (1, 2, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-narrow-passage
description: >
  Reach one of the goals by step 25, through the narrow gaps between the obstacles.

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
  mean: [1, 2, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  obstacle1: {box: {px: [2, 5], py: [4, 6]}}
  obstacle2: {box: {px: [5.5, 9], py: [3.8, 5.7]}}
  obstacle3: {box: {px: [4.6, 8], py: [0.5, 3.5]}}
  obstacle4: {box: {px: [2.2, 4.4], py: [6.4, 11]}}
  goal1: {box: {px: [7, 8], py: [8, 9]}}
  goal2: {box: {px: [9.5, 10.5], py: [1, 2]}}
formula: "G[0,25] (!obstacle1 & !obstacle2 & !obstacle3 & !obstacle4) & F[0,25] (goal1 | goal2)"

solver:
  time_limit: 30
