# Feasibility-search benchmark: a 2-D double integrator whose position sensor is good only near
# the line py = 1. The target box is thin in py, and the steady-state deviation on the direct
# route (py = 0) is about 0.29, more than the box allows (0.4 / 1.645 = 0.24): the plan has to
# detour through the strip first (active perception).
name: search-strip
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["min(4, (py - 1)^2 + 0.0004)", "min(4, (py - 1)^2 + 0.0004)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [10, 5, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [1, 1, 0.01, 0.01]}
eps: 0.05
predicates:
  target: {box: {px: [7, 9], py: [-0.4, 0.4]}}
formula: "F target"
