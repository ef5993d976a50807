# Held-out variant of stlpy's "ReachAvoid" with other geometry and bounds (issue 27 item 6):
# written before the solver was run on it, never tuned on.
# stlpy: ReachAvoid(goal_bounds, obstacle_bounds, T): not_at_obstacle.always(0, T) &
# at_goal.eventually(0, T), on DoubleIntegrator(2) (p += v, v += u), |u| <= 0.5, |v| <= 1,
# positions in [0, 10]^2 (stlpy's README example).
# Parameters: goal (8, 9, 1.5, 2.5), obstacle (4, 6, 2, 7) (xmin, xmax, ymin, ymax), T = 14, x0 = (1, 6, 0, 0).
# Version: deterministic: zero disturbance and initial covariance (every covariance is 0, the chance
# atoms are their mean constraints; the sensor noise is required positive definite and has no effect).
name: stlpy-reach-avoid-shifted
description: >
  Avoid the obstacle at every step up to 14 and reach the goal by step 14.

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
  mean: [1, 6, 0, 0]
  covariance: {diagonal: [0, 0, 0, 0]}

eps: 0.05

predicates:
  obstacle: {box: {px: [4, 6], py: [2, 7]}}
  goal: {box: {px: [8, 9], py: [1.5, 2.5]}}
formula: "G[0,14] !obstacle & F[0,14] goal"

solver:
  time_limit: 30
