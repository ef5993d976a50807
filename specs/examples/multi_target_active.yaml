# Multi-target: visit one target of each of three groups, then stay home.
# Belief-space version of the stlpy benchmark scenario "MultiTarget" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: 2^3 combinations of targets, in any order, with an obstacle in the middle.
# Noise: state dependent: a beacon line at px = 5.0 localizes well (variance 0.0004 there); elsewhere the variance grows with the distance, up to 0.25 (sd 0.5).
name: multi-target-active
description: >
  For each group, visit at least one of its targets; avoid the obstacle; end at home.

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
  obstacle: {box: {px: [4, 6], py: [4, 6]}}
  a1: {box: {px: [1, 2], py: [7, 8]}}
  a2: {box: {px: [8, 9], py: [1, 2]}}
  b1: {box: {px: [4.5, 5.5], py: [8, 9]}}
  b2: {box: {px: [8, 9], py: [4.5, 5.5]}}
  c1: {box: {px: [1, 2], py: [4.5, 5.5]}}
  c2: {box: {px: [7.5, 8.5], py: [7.5, 8.5]}}
  home: {box: {px: [0.5, 1.5], py: [0.5, 1.5]}}
formula: "G !obstacle & F (a1 | a2) & F (b1 | b2) & F (c1 | c2) & F G home"

solver:
  time_limit: 30
