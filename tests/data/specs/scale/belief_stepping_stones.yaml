# The belief stepping stones (issue 25): stlpy's stepping stones with Gaussian noise. The start
# is certain (variance 1e-4), and the poor position sensor (variance 0.25) lets the position sd
# grow towards 0.207 (numpy: 0.1208 at step 8, 0.1335 at step 9). A 0.4 stone needs sd < 0.1216,
# so the small stones hold at no belief from step 9 on, while the goal (1.1 wide) is 7.7 away
# from the start pad, more than 8 steps of at most 0.375 each cover. INFEASIBLE, for a reason
# that needs the bound indexed by the step and the steps the stones need; never feasible.
name: belief-stepping-stones
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.001, 0.001, 0.001, 0.001]}
  noise: {diagonal: [0.25, 0.25]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [0.6, 0.6, 0, 0]
  covariance: {diagonal: [0.0001, 0.0001, 0.0001, 0.0001]}

eps: 0.05
predicates:
  stone1: {box: {px: [0.1, 1.1], py: [0.1, 1.1]}}
  stone2: {box: {px: [1.30, 1.70], py: [1.25, 1.65]}}
  stone3: {box: {px: [1.90, 2.30], py: [1.80, 2.20]}}
  stone4: {box: {px: [2.50, 2.90], py: [2.35, 2.75]}}
  stone5: {box: {px: [3.10, 3.50], py: [2.90, 3.30]}}
  stone6: {box: {px: [3.70, 4.10], py: [3.45, 3.85]}}
  stone7: {box: {px: [4.30, 4.70], py: [4.00, 4.40]}}
  stone8: {box: {px: [4.90, 5.30], py: [4.55, 4.95]}}
  stone9: {box: {px: [5.50, 5.90], py: [5.10, 5.50]}}
  stone10: {box: {px: [6.10, 6.50], py: [5.65, 6.05]}}
  stone11: {box: {px: [6.70, 7.10], py: [6.20, 6.60]}}
  stone12: {box: {px: [7.30, 7.70], py: [6.75, 7.15]}}
  stone13: {box: {px: [7.90, 8.30], py: [7.30, 7.70]}}
  stone14: {box: {px: [8.50, 8.90], py: [7.85, 8.25]}}
  stone15: {box: {px: [9.10, 9.50], py: [8.40, 8.80]}}
  goal: {box: {px: [8.8, 9.9], py: [8.3, 9.9]}}
formula: "(stone1 | stone2 | stone3 | stone4 | stone5 | stone6 | stone7 | stone8 | stone9 | stone10 | stone11 | stone12 | stone13 | stone14 | stone15) U goal"

solver:
  time_limit: 60
