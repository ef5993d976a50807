# HELD OUT (heldout3, issue 27 deadlines): written before the solver was run on it, never tuned on.
# Patrol with a deadline per lap: visit a (left) and b (right) again and again, each within every
# window of 50 steps, and never touch the obstacle block between them: G F[0,50] a & G F[0,50] b &
# G !obs. Constant Gaussian noise: disturbance R = diag(2e-4, 2e-4, 5e-4, 5e-4), sensor
# W = diag(0.01, 0.01) on the positions, initial position variance 0.01.
# Dynamics: exact 2-D double integrator, dt = 0.5 (p += 0.5 v + 0.125 a, v += 0.5 a), |a| <= 0.8,
# |v| <= 1.2 per axis.
# d must be reasonably large: |dpx| <= 0.6 a step, so a -> b (px from < 1.5 to > 8.5) takes >= 12
# steps. Take the last a-visit t before some b-visit; at t + 1, F[0,d] a needs the next a-visit, which
# comes after that b-visit, at >= t + 24: no d below 23 works.
# Expected: FEASIBLE (d = 50 is generous). Hand argument: a rest-to-rest straight move whose longer
# axis has length D takes 6 steps for D <= 1.8 plus one step per extra 0.6. Prefix (1,1) -> A = (1,4)
# [D 3, 8 steps]; loop A -> (5,6.5) -> B = (9,4) -> (5,1.5) -> A, four legs of D 4, 10 steps each:
# loop start l = 8, H = 48, period 40, the mean closes at rest in A. a is visited at 8, 48, 88, ...
# and b at 28, 68, ...: visits of each are 40 <= 50 apart, the first ones by 8 and 28. The legs pass
# the obstacle with a clearance of >= 0.49 in one coordinate (worst near its corners; above it,
# y >= 6.0 > 5.2 where x is in [4.2, 5.8], below it y <= 2.0 < 2.8), visits are at box centres
# (0.5 from every face), and the chance margin q * sd is <= 0.17
# (position sd 0.1 at step 0, <= 0.072 afterwards and on every lap, the noise being constant).
name: heldout3-patrol-obstacle-noise
description: >
  Patrol between a and b around an obstacle, each visited at least once in every 50 steps.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.5
  A: [[1, 0, 0.5, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.125, 0], [0, 0.125], [0.5, 0], [0, 0.5]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0002, 0.0002, 0.0005, 0.0005]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.8, -0.8], upper: [0.8, 0.8]}
  state_bounds: {lower: [0, 0, -1.2, -1.2], upper: [10, 8, 1.2, 1.2]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0005, 0.0005]}

eps: 0.05

predicates:
  a: {box: {px: [0.5, 1.5], py: [3.5, 4.5]}}
  b: {box: {px: [8.5, 9.5], py: [3.5, 4.5]}}
  obs: {box: {px: [4.2, 5.8], py: [2.8, 5.2]}}
formula: "G F[0,50] a & G F[0,50] b & G !obs"

solver:
  time_limit: 30
