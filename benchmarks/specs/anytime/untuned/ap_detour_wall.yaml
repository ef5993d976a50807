# Anytime suite, untuned. Active perception with an obstacle: the beacon sits at (8, 0.5),
# a wall stands between the start and the goal, and the goal at (8, 2) is 0.6 wide in py
# (sd below 0.182). Checked with a numpy Kalman filter along straight legs (not with the
# solver): direct, hovering at the goal, sd 0.230; from a hover at the beacon in 15-20 steps,
# 0.151-0.177. (A first version, beacon at (5, -2), was out of reach by that check.)
name: anytime-ap-detour-wall
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 1.0 * (1 - exp(-((px - 8)^2 + (py - 0.5)^2) / 3))",
                     "0.001 + 1.0 * (1 - exp(-((px - 8)^2 + (py - 0.5)^2) / 3))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -4, -2, -2], upper: [10, 5, 2, 2]}
initial:
  mean: [0, 2, 0, 0]
  covariance: {diagonal: [0.2, 0.2, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [3, 4], py: [0.5, 5]}}
  goal: {box: {px: [7.5, 8.5], py: [1.7, 2.3]}}
formula: "G !wall & F goal"
