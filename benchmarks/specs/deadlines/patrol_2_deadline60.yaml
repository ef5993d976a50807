# Multi-robot patrol: 2 2-D double integrators (8 states), layout 0.
# benchmarks/specs/patrol/patrol_2_layout0.yaml with a deadline per lap (issue 27): every
# region is visited again within 60 steps (15 s), G F[0,60] (the issue's per-lap deadline).
name: patrol-2-layout0-deadline60
system:
  states: [px1, py1, vx1, vy1, px2, py2, vx2, vy2]
  inputs: [ax1, ay1, ax2, ay2]
  dt: 0.25
  A: [[1, 0, 0.25, 0, 0, 0, 0, 0], [0, 1, 0, 0.25, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0, 0.25, 0], [0, 0, 0, 0, 0, 1, 0, 0.25], [0, 0, 0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 0, 0, 1]]
  B: [[0.03125, 0, 0, 0], [0, 0.03125, 0, 0], [0.25, 0, 0, 0], [0, 0.25, 0, 0], [0, 0, 0.03125, 0], [0, 0, 0, 0.03125], [0, 0, 0.25, 0], [0, 0, 0, 0.25]]
  C: [[1, 0, 0, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004, 0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: [0.01, 0.01, 0.01, 0.01]}
  input_bounds: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
  state_bounds: {lower: [0, 0, -1.5, -1.5, 0, 0, -1.5, -1.5], upper: [10, 10, 1.5, 1.5, 10, 10, 1.5, 1.5]}
initial:
  mean: [7.599, 1.345, 0, 0, 3.273, 5.953, 0, 0]
  covariance: {diagonal: [0.01, 0.01, 0.0001, 0.0001, 0.01, 0.01, 0.0001, 0.0001]}
eps: 0.05
predicates:
  a1: {box: {px1: [8.164, 9.164], py1: [7.279, 8.279]}}
  b1: {box: {px1: [1.091, 2.091], py1: [2.541, 3.541]}}
  o1: {box: {px1: [4.168, 6.087], py1: [4.289, 6.531]}}
  a2: {box: {px2: [2.890, 3.890], py2: [8.083, 9.083]}}
  b2: {box: {px2: [6.141, 7.141], py2: [1.179, 2.179]}}
  o2: {box: {px2: [3.827, 6.205], py2: [3.995, 6.267]}}
formula: "G F[0,60] a1 & G F[0,60] b1 & G !o1 & G F[0,60] a2 & G F[0,60] b2 & G !o2"
solver:
  time_limit: 60
