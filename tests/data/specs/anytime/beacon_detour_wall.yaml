# Active perception with a detour (issue 22, item 4): a 2-D double integrator (dt 0.2) must pass
# a smooth radio beacon at (4.5, 3.5) (position variance 0.001 there, about 2 far away) before
# it can certify the target box at (6, 1.5) (sd below 0.3 / 1.645 = 0.18 in py), then stay clear
# of the wall. BMC first proposes paths whose loop must stay in the target, where the spread
# grows past the box: those searches fail, and the plan is the one that leaves the target.
# Before the anytime schedule each failing path got 20 searches first (41 iterations to a plan
# on every seed); now the first round is short and failed paths are retried later.
name: beacon-detour-wall
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.001 + 2 * (1 - exp(-((px - 4.5)^2 + (py - 3.5)^2) / 5))",
                     "0.001 + 2 * (1 - exp(-((px - 4.5)^2 + (py - 3.5)^2) / 5))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [9, 7, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.25, 0.25, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [1.5, 2.5], py: [0.3, 2.8]}}
  target: {box: {px: [5, 7], py: [1.2, 1.8]}}
formula: "G !wall & F target"
