# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Key and door: a partition wall at x in [8, 9] splits the room; its only gap (y in [3.5, 5.5]) is the
# door. The goal is behind the door, straight right of the start; the key is up and to the left, off
# the straight line to the goal. Stay off the walls for steps 0..50, reach the goal by 50, and do not
# enter the door before the key has been visited (by step 50).
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis. Deterministic: zero disturbance and initial covariance.
# Expected: FEASIBLE. Hand argument (no plan computed): a rest-to-rest straight move whose longer axis
# has length D takes 6 steps for D <= 1.8 plus one step per extra 0.6. Legs (2,4.5) -> key centre
# (3.5,8) [D 3.5, 9 steps; key at step 9, x <= 3.5 < 8 so never in the door before] -> (7.5,4.5)
# [D 4, 10 steps; x <= 7.5, clear of walls and door] -> (12,4.5) [D 4.5, 11 steps; y = 4.5 passes the
# door 1 from both walls] = 30 steps, ending at rest inside the goal; hold still to step 50.
# The door box overlaps the walls by 0.1 so no point of the gap is outside both door and walls.
name: heldout3-key-door-det
description: >
  Fetch the key (off the straight path) before passing the single door in a partition wall; reach the
  goal behind it by step 50.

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
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [14, 9, 1.2, 1.2]}

initial:
  mean: [2, 4.5, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  wall_lo: {box: {px: [8, 9], py: [0, 3.5]}}
  wall_hi: {box: {px: [8, 9], py: [5.5, 9]}}
  door: {box: {px: [8, 9], py: [3.4, 5.6]}}
  key: {box: {px: [3, 4], py: [7.5, 8.5]}}
  goal: {box: {px: [11.5, 12.5], py: [4, 5]}}
formula: "G[0,50] (!wall_lo & !wall_hi) & F[0,50] goal & (!door U[0,50] key)"

solver:
  time_limit: 30
