# Reach-avoid: reach the goal without touching the obstacle.
# Belief-space version of the stlpy benchmark scenario "ReachAvoid" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: the obstacle sits between the start and the goal, so the path must bend around it.
# Noise: state dependent: a beacon line at px = 7.5 localizes well (variance 0.0004 there); elsewhere the variance grows with the distance, up to 0.25 (sd 0.5).
name: reach-avoid-active
description: >
  Avoid the obstacle until the goal is reached.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["min(0.25, 0.0004 + (px - 7.5)^2 / 16)", "min(0.25, 0.0004 + (px - 7.5)^2 / 16)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  goal: {box: {px: [7, 8], py: [8, 9]}}
formula: "!obstacle U goal"

solver:
  time_limit: 30
