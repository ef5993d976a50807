# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Warehouse slalom: three walls touching the workspace edge (w1, w3 from the floor y = 0, w2 from the
# ceiling y = 8); stay off all three for steps 0..70 and visit the goal by step 70.
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis. Deterministic: zero disturbance and initial covariance.
# Expected: FEASIBLE, with slack. Hand argument (no plan computed): per axis, a rest-to-rest move of
# length D takes 6 steps for D <= 1.8 (accelerate 3 steps, brake 3, covering 0.9 each) plus one step
# per extra 0.6 (coasting at 1.2). Scaling the other axis' accelerations by the ratio of lengths keeps
# the mean on the straight segment. Axis-aligned legs (1,1) -> (2,6.5) -> (5,6.5) -> (5,1.5) ->
# (8,1.5) -> (8,6.5) -> (11,6.75): lengths 5.5, 3, 5, 3, 5, 3, steps 13 + 8 + 12 + 8 + 12 + 8 = 61;
# then hold still (zero input) to step 70. Clearances >= 1: x = 2 left of w1, y = 6.5 over w1 and w3
# (tops at 5), x = 5 between w1 and w2, y = 1.5 under w2 (bottom at 3), x = 8 between w2 and w3; the
# end point is inside the goal (0.5 from its x faces, 0.75 from its y faces). 61 <= 70, and a plan
# that does not stop at the corners is much faster.
name: heldout3-warehouse-walls-det
description: >
  Slalom over, under and over three walls touching the workspace edge and reach the goal by step 70.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.5
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0, 0, 0, 0]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.8, -0.8], upper: [0.8, 0.8]}
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [12, 8, 1.2, 1.2]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  w1: {box: {px: [3, 4], py: [0, 5]}}
  w2: {box: {px: [6, 7], py: [3, 8]}}
  w3: {box: {px: [9, 10], py: [0, 5]}}
  goal: {box: {px: [10.5, 11.5], py: [6, 7.5]}}
formula: "G[0,70] (!w1 & !w2 & !w3) & F[0,70] goal"

solver:
  time_limit: 30
