# Anytime suite, untuned. Stepping stones under a weaker sensor (variance 0.04) and a
# larger disturbance, with gaps that the belief must jump: the stones are 0.9 wide and
# overlap by 0.1, so the mean may step between them only where both hold.
name: anytime-stones-sparse
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0004, 0.0004, 0.001, 0.001]}
  noise: {diagonal: [0.04, 0.04]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5], upper: [8, 8, 1.5, 1.5]}
initial:
  mean: [0.6, 0.6, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  s1: {box: {px: [0.0, 1.2], py: [0.0, 1.2]}}
  s2: {box: {px: [1.1, 2.0], py: [0.3, 1.2]}}
  s3: {box: {px: [1.9, 2.8], py: [0.6, 1.5]}}
  s4: {box: {px: [2.4, 3.3], py: [1.4, 2.3]}}
  s5: {box: {px: [2.9, 3.8], py: [2.2, 3.1]}}
  s6: {box: {px: [3.7, 4.6], py: [2.6, 3.5]}}
  goal: {box: {px: [4.5, 5.5], py: [2.6, 3.6]}}
formula: "(s1 | s2 | s3 | s4 | s5 | s6) U goal"
