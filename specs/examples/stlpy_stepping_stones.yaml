# Translation of the stlpy benchmark scenario "SteppingStones" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: SteppingStones(num_stones, T): on_any_stone.always(0, T) & at_goal.eventually(0, T), on
# DoubleIntegrator(2), |u| <= 0.5, |v| <= 1, positions in [0, 10]^2. stlpy draws the stones at random;
# here they are fixed: 8 stones of about 1 x 1, the goal stone (7.5, 8.5, 6.7, 7.7).
# Parameters: T = 20, x0 = (1, 1, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-stepping-stones
description: >
  Be on a stone at every step up to 20 (the positions are one step apart, the run may jump the gaps) and reach the goal stone by step 20.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 1
  A: [[1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0, 0], [0, 0], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0, 0, 0, 0]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-0.5, -0.5], upper: [0.5, 0.5]}
  state_bounds: {lower: [0, 0, -1, -1], upper: [10, 10, 1, 1]}

initial:
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  stone1: {box: {px: [0.5, 1.5], py: [0.5, 1.5]}}
  stone2: {box: {px: [2, 3], py: [0.8, 1.8]}}
  stone3: {box: {px: [3.5, 4.5], py: [1.5, 2.5]}}
  stone4: {box: {px: [4.9, 5.9], py: [2.5, 3.5]}}
  stone5: {box: {px: [5.5, 6.5], py: [4, 5]}}
  stone6: {box: {px: [6.8, 7.8], py: [5.2, 6.2]}}
  stone7: {box: {px: [2.5, 3.5], py: [3, 4]}}
  stone8: {box: {px: [1.2, 2.2], py: [4.5, 5.5]}}
  goal: {box: {px: [7.5, 8.5], py: [6.7, 7.7]}}
formula: "G[0,20] (stone1 | stone2 | stone3 | stone4 | stone5 | stone6 | stone7 | stone8 | goal) & F[0,20] goal"

solver:
  time_limit: 30
