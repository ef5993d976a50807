# HELD OUT (issue 27 deadlines): written before the solver was run on it, never tuned on.
# specs/examples/door_puzzle.yaml with deadlines: key 1 within 80 steps, settle in the goal within 150.
# Door puzzle: pick up each key before passing its door.
# Belief-space version of the stlpy benchmark scenario "DoorPuzzle" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: the order matters (key1 before door1, key2 before door2), and the keys lie off the straight path.
# Noise: constant, position variance 0.01 (sd 0.1).
name: door-puzzle-deadline
description: >
  The goal is behind two doors; a door may be entered only after its key was visited.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  door1: {box: {px: [3, 4], py: [0, 10]}}
  door2: {box: {px: [6, 7], py: [0, 10]}}
  key1: {box: {px: [1, 2], py: [8, 9]}}
  key2: {box: {px: [4.5, 5.5], py: [1, 2]}}
  goal: {box: {px: [8, 9], py: [4.5, 5.5]}}
formula: "(!door1 U[0,80] key1) & (!door2 U key2) & F[0,150] G goal"

solver:
  time_limit: 30
