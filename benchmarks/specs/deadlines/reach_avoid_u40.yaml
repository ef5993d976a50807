# specs/examples/reach_avoid_deadline.yaml with the formula below (tuned on: the horizon MILP was developed on it).
# Reach-avoid with a deadline (spec v1.2): reach the goal within 200 steps (50 s) without
# touching the obstacle. specs/examples/reach_avoid.yaml with the time bound U[0,200]: a 2-D
# double integrator (position += 0.25 v + 0.03125 a, v += 0.25 a). The deadline is loose: the
# untimed plan meets it (exact timing in the continuous layer is not built yet, docs/semantics.md).
# Hard: the obstacle sits between the start and the goal, so the path must bend around it.
# Noise: constant, position variance 0.01 (sd 0.1).
name: reach-avoid-deadline-u40
description: >
  Avoid the obstacle until the goal is reached, within 200 steps.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  goal: {box: {px: [7, 8], py: [8, 9]}}
formula: "!obstacle U[0,40] goal"

solver:
  time_limit: 30
