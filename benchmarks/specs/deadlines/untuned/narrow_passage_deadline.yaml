# HELD OUT (issue 27 deadlines): written before the solver was run on it, never tuned on.
# specs/examples/narrow_passage.yaml with a deadline: settle in the goal within 60 steps.
# Narrow passage: squeeze between two obstacles to the goal.
# Belief-space version of the stlpy benchmark scenario "NarrowPassage" (Kurtz & Lin): a 2-D double
# integrator (position += 0.25 v + 0.03125 a, v += 0.25 a), untimed PRTL formula.
# Hard: the gap between the two parts of the wall is 1.0 wide, so the belief must be certain enough to pass.
# Noise: constant, position variance 0.01 (sd 0.1).
name: narrow-passage-deadline
description: >
  Reach a goal behind a wall with one narrow gap, avoiding both parts of the wall.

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
  wall1: {box: {px: [4.5, 5.5], py: [0, 4.5]}}
  wall2: {box: {px: [4.5, 5.5], py: [5.5, 10]}}
  goal: {box: {px: [8, 9], py: [8, 9]}}
formula: "G (!wall1 & !wall2) & F[0,60] G goal"

solver:
  time_limit: 30
