# Feasibility-search benchmark: a 2-D double integrator (stlpy style, dt 0.2) with a good
# position sensor must stay out of an obstacle and come to rest in the goal.
name: search-reach-avoid
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0004, 0.0004, 0.0025, 0.0025]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -2, -2], upper: [10, 10, 2, 2]}
initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.04, 0.04, 0.01, 0.01]}
eps: 0.05
predicates:
  obstacle: {box: {px: [3, 7], py: [2, 8]}}
  goal: {box: {px: [7.5, 9.5], py: [7.5, 9.5]}}
formula: "G !obstacle & F G goal"
