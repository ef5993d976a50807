# Narrow passage (specs/examples/narrow_passage.yaml): the same boxes and start; the formula is
# the reach-avoid form "(!wall1 & !wall2) U goal" that SST also solves (the example asks F G goal).
# Belief-space version (column 4 of docs/benchmarks.md): the example suite's noise.
name: narrow-passage-belief
description: >
  Reach the goal through the 1.0 wide gap in the wall, avoiding both parts of it.

system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  # The example suite's constant noise (position variance 0.01, sd 0.1).
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5]}

initial:
  mean: [1.0, 1.0, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}

eps: 0.05

predicates:
  wall1: {box: {px: [4.5, 5.5], py: [0, 4.5]}}
  wall2: {box: {px: [4.5, 5.5], py: [5.5, 10]}}
  goal: {box: {px: [8, 9], py: [8, 9]}}
formula: "(!wall1 & !wall2) U goal"
