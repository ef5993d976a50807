# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Corridor window: be inside the corridor (a long thin box) at every step 10..30, reach the goal by
# step 40, and stay off the obstacle (a block touching the top edge, between start and goal) for steps
# 0..40. The straight line from the start to the goal crosses the obstacle.
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis. Deterministic: zero disturbance and initial covariance.
# Expected: FEASIBLE. Hand argument (no plan computed): a rest-to-rest straight move whose longer axis
# has length D takes 6 steps for D <= 1.8 plus one step per extra 0.6. (1,5) -> (3.5,2.5) [D 2.5,
# 8 steps, x <= 3.5 < 4 so left of the obstacle; in the corridor from step 8, hold to step 10] ->
# (12.5,2.5) [steps 10..28, D 9, 18 steps, y = 2.5 inside the corridor and below the obstacle
# (bottom 3.5); hold to step 30] -> (14.5,5.5) [steps 30..38, D 3, 8 steps, x >= 12.5 > 10 right of
# the obstacle], ending at rest inside the goal at step 38 <= 40.
name: heldout3-corridor-window-det
description: >
  Be in the corridor during steps 10..30, reach the goal by step 40, never touch the obstacle.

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
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [16, 7, 1.2, 1.2]}

initial:
  mean: [1, 5, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  corridor: {box: {px: [3, 13], py: [2, 3]}}
  obstacle: {box: {px: [4, 10], py: [3.5, 7]}}
  goal: {box: {px: [14, 15], py: [5, 6]}}
formula: "G[10,30] corridor & F[0,40] goal & G[0,40] !obstacle"

solver:
  time_limit: 30
