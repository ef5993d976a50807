# New held-out problem (issue 14, session h15c; written before any change to the search and
# never tuned on): a 2-D double integrator, dt 0.2, |a| <= 1, an L-shaped wall (a horizontal
# arm along the top and a vertical arm down the right) round the start, with an off-centre door
# in the vertical arm near its lower end; the goal is outside the L, beyond the top-right corner.
name: heldout-ell-deterministic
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
  mean: [5.0, 5.0, 0, 0]
  covariance: {diagonal: [1.0e-12, 1.0e-12, 1.0e-12, 1.0e-12]}

eps: 0.05

predicates:
  arm_top: {box: {px: [2, 10], py: [9, 10]}}
  arm_upper: {box: {px: [9, 10], py: [3.2, 9]}}
  arm_lower: {box: {px: [9, 10], py: [0, 2.4]}}
  goal: {box: {px: [11.5, 13], py: [11.5, 13]}}
formula: "(!arm_top & !arm_upper & !arm_lower) U goal"
