# Anytime suite, untuned (written before the anytime search was changed; never tuned on).
# Active perception: a 2-D double integrator must detour north to a smooth beacon at (6.5, 1.5)
# before it can certify a small goal at (7, 0): far from the beacon the position variance is
# about 0.6, so the goal (0.6 wide: sd below 0.182 at 95 %) is out of reach on the direct route.
# Checked with a numpy Kalman filter along straight legs (not with the solver): the direct route,
# hovering at the goal, settles at sd 0.193; hovering at the beacon and then reaching the goal
# in 15-20 steps gives sd 0.138-0.157. (A first version with the beacon at (2, 4) turned out
# out of reach by that check: sd 0.22 after the shortest leg.)
name: anytime-ap-detour-north
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.0005 + 0.6 * (1 - exp(-((px - 6.5)^2 + (py - 1.5)^2) / 3))",
                     "0.0005 + 0.6 * (1 - exp(-((px - 6.5)^2 + (py - 1.5)^2) / 3))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -2, -2, -2], upper: [10, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.5, 0.5, 0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {px: [6.7, 7.3], py: [-0.3, 0.3]}}
formula: "F goal"
