# Sequencing: visit a, then b, then c, never touching the obstacle (boxes from
# specs/examples/multi_target.yaml: a = a1, b = b2, c = c1). OMPL's LTLPlanner takes the co-safe
# part F(a & F(b & F c)) and the safety part G !obstacle. idprtl's finite plans satisfy G only where
# it is released, so its formula ends in a loop that stays in c: F(a & F(b & F G c)).
# Belief-space version (column 4 of docs/benchmarks.md): the example suite's noise.
name: sequencing-belief
description: >
  Visit a, b and c in this order, then stay in c; never touch the obstacle.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # The example suite's constant noise (position variance 0.01, sd 0.1).
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  obstacle: {box: {px: [4, 6], py: [4, 6]}}
  a: {box: {px: [1, 2], py: [7, 8]}}
  b: {box: {px: [8, 9], py: [4.5, 5.5]}}
  c: {box: {px: [1, 2], py: [4.5, 5.5]}}
formula: "G !obstacle & F (a & F (b & F G c))"
