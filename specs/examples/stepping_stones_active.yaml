# Stepping stones: stay on the stones until the goal.
# Belief-space version of the stlpy benchmark scenario "SteppingStones" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: the run may only move over a chain of small, overlapping stones; every step must be certainly on one.
# Noise: state dependent: a beacon line at px = 5.0 localizes well (variance 0.0004 there); elsewhere the variance grows with the distance, up to 0.25 (sd 0.5).
name: stepping-stones-active
description: >
  Move from the start to the goal staying on the stones all the way.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["min(0.25, 0.0004 + (px - 5.0)^2 / 16)", "min(0.25, 0.0004 + (px - 5.0)^2 / 16)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  s1: {box: {px: [0.3, 2.3], py: [0.3, 2.3]}}
  s2: {box: {px: [1.8, 3.8], py: [1.5, 3.5]}}
  s3: {box: {px: [3.3, 5.3], py: [2.7, 4.7]}}
  s4: {box: {px: [4.8, 6.8], py: [3.9, 5.9]}}
  s5: {box: {px: [6.3, 8.3], py: [5.1, 7.1]}}
  goal: {box: {px: [7.8, 9.3], py: [6.6, 8.1]}}
formula: "(s1 | s2 | s3 | s4 | s5) U goal"

solver:
  time_limit: 30
