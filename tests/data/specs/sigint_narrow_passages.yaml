# Three walls with gaps (the last one 0.2 wide) and three regions to visit in any order before a
# goal behind the walls: a slow solve for the Ctrl-C tests (tests/python/test_sigint.py,
# tests/interrupt_test.cc). On an idle machine of 2026 its solve (--time-limit 60) spends about
# 1 s in the up-front emptiness check (Z3; 10 state subformulas), then about 9 s in the convex
# stage's LPs (CLP) and some in the Sparse-RRT, and ends feasible after 10-15 s.
name: narrow-passages-slow
description: three walls with narrow gaps and three regions to visit, for interrupt tests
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
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [20, 10, 1.5, 1.5]}
initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  w1a: {box: {px: [4.5, 5.5], py: [0, 4.5]}}
  w1b: {box: {px: [4.5, 5.5], py: [5.5, 10]}}
  w2a: {box: {px: [9.5, 10.5], py: [0, 1.5]}}
  w2b: {box: {px: [9.5, 10.5], py: [2.5, 10]}}
  w3a: {box: {px: [14.5, 15.5], py: [0, 7.9]}}
  w3b: {box: {px: [14.5, 15.5], py: [8.1, 10]}}
  a: {box: {px: [7, 8], py: [8, 9]}}
  b: {box: {px: [12, 13], py: [1, 2]}}
  c: {box: {px: [2, 3], py: [8, 9]}}
  goal: {box: {px: [18, 19], py: [8, 9]}}
formula: "G !w1a & G !w1b & G !w2a & G !w2b & G !w3a & G !w3b & F a & F b & F c & F G goal"
