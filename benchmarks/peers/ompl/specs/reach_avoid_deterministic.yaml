# Reach-avoid (specs/examples/reach_avoid.yaml): the same boxes, start and formula.
# Vanishing noise: idprtl solves the belief limit, the deterministic problem OMPL solves.
name: reach-avoid-deterministic
description: >
  Avoid the obstacle until the goal is reached.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # Vanishing noise: the belief limit of a deterministic system (means are the states).
  disturbance: {diagonal: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-10]}
  noise: {diagonal: [1.0e-8, 1.0e-8]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 2.0, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  obstacle: {box: {px: [3, 5], py: [4, 6]}}
  goal: {box: {px: [7, 8], py: [8, 9]}}
formula: "!obstacle U goal"
