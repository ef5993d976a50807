# Anytime suite, untuned. The closed-loop quadrotor inspection with the camera field offset to the
# side of the poles (py = 5.2) and taller pole boxes.
name: anytime-cl-quadrotor-side-camera
description: >
  Staying away from the power line, take pictures of the top of two poles and return to the
  charging station (both poles, pole1 first).

system:
  states: [px, py, pz, vx, vy, vz]
  inputs: [ax, ay, az]
  dt: 0.2
  # Per axis a double integrator: position += 0.2 v + 0.02 a, v += 0.2 a.
  A: [[1, 0, 0, 0.2, 0, 0],
      [0, 1, 0, 0, 0.2, 0],
      [0, 0, 1, 0, 0, 0.2],
      [0, 0, 0, 1, 0, 0],
      [0, 0, 0, 0, 1, 0],
      [0, 0, 0, 0, 0, 1]]
  B: [[0.02, 0, 0],
      [0, 0.02, 0],
      [0, 0, 0.02],
      [0.2, 0, 0],
      [0, 0.2, 0],
      [0, 0, 0.2]]
  C: [[1, 0, 0, 0, 0, 0],
      [0, 1, 0, 0, 0, 0],
      [0, 0, 1, 0, 0, 0]]
  disturbance: {diagonal: [0.0004, 0.0004, 0.0004, 0.0025, 0.0025, 0.0025]}
  # GPS variance 0.25; the camera field of this variant (see the header), floor 0.02^2.
  noise: {diagonal: ["min(0.25, 0.6*((py-5.2)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, 0.6*((py-5.2)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, 0.6*((py-5.2)^2 + (pz-3.4)^2)^2 + 0.0004)"]}
  input_bounds: {lower: [-1, -1, -1], upper: [1, 1, 1]}
  state_bounds: {lower: [-1, -1, 0, -2, -2, -2], upper: [11, 11, 6, 2, 2, 2]}

initial:
  mean: [0.75, 0.75, 0.75, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.05, 0.01, 0.01, 0.01]}

eps: 0.05

predicates:
  line:  {box: {px: [1, 9], py: [4.8, 5.2], pz: [0, 3]}}        # the power line (obstacle)
  pline: {box: {px: [1, 9], py: [4.7, 5.3], pz: [3.1, 4]}}      # the space over the line
  pole1: {box: {px: [1.6, 2.4], py: [4.7, 5.5], pz: [3.1, 3.8]}}
  pole2: {box: {px: [7.6, 8.4], py: [4.7, 5.5], pz: [3.1, 3.8]}}
  home:  {box: {px: [0, 2], py: [0, 2], pz: [0, 2]}}

formula: "G !line & F(pole1 & F pole2) & F G home"

execution: {controller: lqr, state_weight: 10, input_weight: 1, chance: closed_loop, noise: expected}
