# Infeasible, proved for every plan of every length: stay left of the wall forever and yet
# eventually reach a goal on the right. The abstraction has no run of any length that satisfies
# the formula (proof: abstraction-empty).
name: infeasible-by-abstraction
description: >
  G left & F goal with disjoint left and goal regions.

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
  left: {box: {px: [0, 4]}}
  goal: {box: {px: [7, 8], py: [7, 8]}}
formula: "G left & F goal"

solver:
  time_limit: 10
