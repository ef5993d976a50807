# The quadrotor inspection task under closed-loop chances (docs/closed_loop.md): the chances
# are certified for the true state under the spec's LQR controller (N(m, S + D)). Against
# quadrotor_inspection_both.yaml: the camera field is centred at the pole tops, the pole boxes
# are wider, the state weight is 10 and the initial covariance 0.05 per position axis (with the
# paper's values no closed-loop plan exists). GPS alone leaves a closed-loop position sd of
# about 0.32, the pole boxes need below about 0.18: active perception is still needed.
name: quadrotor-inspection-closed-loop-nominal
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
  # GPS variance 0.25; the camera is best near the top of the line (y = 5, z = 3), floor 0.02^2.
  noise: {diagonal: ["min(0.25, ((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, ((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, ((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)"]}
  input_bounds: {lower: [-1, -1, -1], upper: [1, 1, 1]}
  state_bounds: {lower: [-1, -1, 0, -2, -2, -2], upper: [11, 11, 6, 2, 2, 2]}

initial:
  mean: [0.75, 0.75, 0.75, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.05, 0.01, 0.01, 0.01]}

eps: 0.05

predicates:
  line:  {box: {px: [1, 9], py: [4.8, 5.2], pz: [0, 3]}}        # the power line (obstacle)
  pline: {box: {px: [1, 9], py: [4.7, 5.3], pz: [3.1, 4]}}      # the space over the line
  pole1: {box: {px: [1.7, 2.3], py: [4.6, 5.4], pz: [3.1, 3.7]}}
  pole2: {box: {px: [7.7, 8.3], py: [4.6, 5.4], pz: [3.1, 3.7]}}
  home:  {box: {px: [0, 1.5], py: [0, 1.5], pz: [0, 1.5]}}

formula: "G !line & F(pole1 & F pole2) & F G home"

execution: {controller: lqr, state_weight: 10, input_weight: 1, chance: closed_loop}
