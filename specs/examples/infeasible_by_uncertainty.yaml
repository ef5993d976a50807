# Infeasible only because of uncertainty: the goal is a 0.3 x 0.3 box, but with a poor sensor
# (variance 0.25 everywhere) the position deviation never falls below about 0.1, so the 95%
# chance constraint cannot hold inside it. The mean abstraction has paths (the mean can be in
# the goal), but the covariance lower bound (constant noise: every plan's covariances) rules
# the goal out after step 0: infeasible, proof covariance-lower-bound. Never `feasible`.
name: infeasible-by-uncertainty
description: >
  Reach and stay in a box smaller than the belief's confidence region can ever be.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.25, 0.25]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 2.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  goal: {box: {px: [5, 5.3], py: [5, 5.3]}}
formula: "F G goal"

solver:
  time_limit: 10
  max_bound: 4
