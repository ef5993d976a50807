# HELD OUT (issue 27 deadlines): written before the solver was run on it, never tuned on.
# specs/examples/either_or.yaml with deadlines: a target within 50 steps, settle in the goal within 90.
# Either-or: visit one of two targets, then stay at the goal.
# Belief-space version of the stlpy benchmark scenario "EitherOr" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: a disjunction (two ways to satisfy the task) and a loop at the end.
# Noise: constant, position variance 0.01 (sd 0.1).
name: either-or-deadline
description: >
  Visit target1 or target2, avoid the obstacle always, and finally stay at the goal.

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
  mean: [2.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  target1: {box: {px: [1, 2.5], py: [6, 7.5]}}
  target2: {box: {px: [6, 7.5], py: [1, 2.5]}}
  goal: {box: {px: [7, 8.5], py: [7.5, 9]}}
formula: "G !obstacle & F[0,50] (target1 | target2) & F[0,90] G goal"

solver:
  time_limit: 30
