# New held-out problem (issue 22, this session; written and registered before it was run, never
# tuned on): a 2-D double integrator, dt 0.2, |a| <= 1. Three staggered walls (a comb): open at the top, the bottom and the top again, so the run snakes three times across the map.
name: heldout-comb-deterministic
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # Vanishing noise: the belief limit of a deterministic system (means are the states).
  disturbance: {diagonal: [1.0e-10, 1.0e-10, 1.0e-10, 1.0e-10]}
  noise: {diagonal: [1.0e-8, 1.0e-8]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [14, 14, 1, 1]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  tooth_a: {box: {px: [3, 4], py: [0, 10]}}
  tooth_b: {box: {px: [6.5, 7.5], py: [4, 14]}}
  tooth_c: {box: {px: [10, 11], py: [0, 10]}}
  goal: {box: {px: [12, 13.5], py: [1, 2.5]}}
formula: "(!tooth_a & !tooth_b & !tooth_c) U goal"
