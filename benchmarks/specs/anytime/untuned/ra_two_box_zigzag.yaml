# Anytime suite, untuned. OMPL-class reach-avoid: two walls leave a zigzag corridor
# (down through a gap at the top right, then up around the second wall), constant noise.
name: anytime-ra-zigzag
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
  mean: [1, 1, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  w1: {box: {px: [3, 4], py: [0, 7.5]}}
  w2: {box: {px: [6, 7], py: [2.5, 10]}}
  goal: {box: {px: [8.5, 9.5], py: [8.5, 9.5]}}
formula: "G (!w1 & !w2) & F goal"
