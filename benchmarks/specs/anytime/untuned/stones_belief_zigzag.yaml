# Anytime suite, untuned. Stepping-stone geometry under Gaussian noise, feasible: stones in a
# zigzag (up, right, up, right), each 0.7 wide, a position sensor of variance 0.01; the path
# must stay on stones until the goal.
name: anytime-stones-zigzag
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
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [8, 8, 1.5, 1.5]}
initial:
  mean: [0.6, 0.6, 0, 0]
  covariance: {diagonal: [0.005, 0.005, 0.0001, 0.0001]}
eps: 0.05
predicates:
  s1: {box: {px: [0.1, 1.1], py: [0.1, 1.1]}}
  s2: {box: {px: [0.3, 1.0], py: [1.0, 1.7]}}
  s3: {box: {px: [0.9, 1.6], py: [1.5, 2.2]}}
  s4: {box: {px: [1.5, 2.2], py: [1.6, 2.3]}}
  s5: {box: {px: [2.0, 2.7], py: [2.2, 2.9]}}
  s6: {box: {px: [2.6, 3.3], py: [2.3, 3.0]}}
  s7: {box: {px: [3.1, 3.8], py: [2.9, 3.6]}}
  s8: {box: {px: [3.7, 4.4], py: [3.0, 3.7]}}
  goal: {box: {px: [4.2, 5.0], py: [3.5, 4.3]}}
formula: "(s1 | s2 | s3 | s4 | s5 | s6 | s7 | s8) U goal"
