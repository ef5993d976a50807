# Translation of the stlpy benchmark scenario "DoorPuzzle" (Kurtz & Lin) with its time bounds (spec v1.2).
# stlpy: DoorPuzzle(T, N): obstacle_avoidance.always(0, T) & at_goal.eventually(0, T) & for each of
# the N key/door pairs no_door_i.until(key_i, 0, T), on DoubleIntegrator(2), |u| <= 0.5, |v| <= 1,
# positions in [0, 15] x [0, 20]. The walls reach the workspace's edge (stlpy's go 0.01 past it).
# Parameters: N = 2, T = 60, x0 = (6, 10, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-door-puzzle
description: >
  Reach the goal behind 2 doors by step 60; a door may be entered only after its key.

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
  state_bounds: {lower: [0, 0, -1, -1], upper: [15, 20, 1, 1]}

initial:
  mean: [6, 10, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  wall1: {box: {px: [8, 15], py: [0, 8]}}
  wall2: {box: {px: [8, 15], py: [12, 20]}}
  wall3: {box: {px: [3.5, 5], py: [0, 8]}}
  wall4: {box: {px: [3.5, 5], py: [12, 20]}}
  door1: {box: {px: [12.8, 14], py: [7.99, 12.01]}}
  door2: {box: {px: [11.5, 12.7], py: [7.99, 12.01]}}
  key1: {box: {px: [1, 2], py: [1, 2]}}
  key2: {box: {px: [1, 2], py: [17, 18]}}
  goal: {box: {px: [14.1, 14.9], py: [8.1, 11.9]}}
formula: "G[0,60] (!wall1 & !wall2 & !wall3 & !wall4) & F[0,60] goal & (!door1 U[0,60] key1) & (!door2 U[0,60] key2)"

solver:
  time_limit: 30
