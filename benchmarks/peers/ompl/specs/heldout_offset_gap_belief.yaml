# New held-out problem (issue 22, this session; written and registered before it was run, never
# tuned on): a 2-D double integrator, dt 0.2, |a| <= 1. One vertical wall across the map with a 1.5-wide gap near its lower end; start high on the left, goal high on the right, so the run dips down to the gap and climbs back.
name: heldout-offset-gap-belief
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # The example suite's constant noise.
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [14, 14, 1, 1]}

initial:
  mean: [1.5, 11, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall_low: {box: {px: [6.5, 7.5], py: [0, 2.0]}}
  wall_high: {box: {px: [6.5, 7.5], py: [3.5, 14]}}
  goal: {box: {px: [11, 12.5], py: [10.5, 12]}}
formula: "(!wall_low & !wall_high) U goal"
