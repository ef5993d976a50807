# Anytime suite, untuned. Active perception with an obstacle: the beacon sits south at (5, -2),
# a wall stands between the start and the goal, and the goal at (8, 2) is 0.5 wide in py.
name: anytime-ap-detour-wall
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 1.0 * (1 - exp(-((px - 5)^2 + (py + 2)^2) / 4))",
                     "0.001 + 1.0 * (1 - exp(-((px - 5)^2 + (py + 2)^2) / 4))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -4, -2, -2], upper: [10, 5, 2, 2]}
initial:
  mean: [0, 2, 0, 0]
  covariance: {diagonal: [0.2, 0.2, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [3, 4], py: [0.5, 5]}}
  goal: {box: {px: [7.5, 8.5], py: [1.75, 2.25]}}
formula: "G !wall & F goal"
