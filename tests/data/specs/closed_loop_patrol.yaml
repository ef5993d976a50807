# A closed-loop patrol under state-dependent noise (tests/synthesis_refinement_test.cc: with the
# Sparse-RRT alone every cell is reached but the loop does not close, search after search).
name: closed-loop-patrol
system:
  states: [x, y, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1,0,0.25,0],[0,1,0,0.25],[0,0,1,0],[0,0,0,1]]
  B: [[0.03125,0],[0,0.03125],[0.25,0],[0,0.25]]
  C: [[1,0,0,0],[0,1,0,0]]
  disturbance: {diagonal: [0.0005, 0.0005, 0.002, 0.002]}
  noise: {diagonal: ["0.01 + 0.02*((x-5)^2 + (y-2)^2)", "0.01 + 0.02*((x-5)^2 + (y-2)^2)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [0, 0, -2, -2], upper: [10, 8, 2, 2]}
initial: {mean: [1, 1, 0, 0], covariance: {diagonal: [0.02, 0.02, 0.01, 0.01]}}
eps: 0.05
predicates:
  a: {box: {x: [3.5, 4.5], y: [1, 2.5]}}
  b: {box: {x: [6, 7.5], y: [1, 3]}}
  o: {box: {x: [4.8, 5.6], y: [3.5, 8]}}
formula: "G F a & G F b & G !o"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop}
