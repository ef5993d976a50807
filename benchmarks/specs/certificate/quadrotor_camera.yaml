# Statistical-certificate benchmark (issue 24), class 3: a camera field on a quadrotor-like task,
# under closed-loop chances on the nominal noise (W at the nominal means). Written before the
# certificate was built and not tuned on it. Against quadrotor_inspection_closed_loop_nominal.yaml
# the camera field is another one: quadratic (not quartic) in the distance to the line top
# (y = 5, z = 3.4), capped at the GPS variance 0.25, plus a weak px term
# (0.001 (px - 5)^2, 0.009 at the poles); the pole boxes are 0.8 wide in px.
name: cert-quadrotor-camera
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
  # GPS variance 0.25; the camera is best at the line top (y = 5, z = 3.4), floor 0.02^2.
  noise: {diagonal: ["min(0.25, 0.0004 + 0.6*((py-5)^2 + (pz-3.4)^2) + 0.001*(px-5)^2)",
                     "min(0.25, 0.0004 + 0.6*((py-5)^2 + (pz-3.4)^2) + 0.001*(px-5)^2)",
                     "min(0.25, 0.0004 + 0.6*((py-5)^2 + (pz-3.4)^2) + 0.001*(px-5)^2)"]}
  input_bounds: {lower: [-1, -1, -1], upper: [1, 1, 1]}
  state_bounds: {lower: [-1, -1, 0, -2, -2, -2], upper: [11, 11, 6, 2, 2, 2]}

initial:
  mean: [0.75, 0.75, 0.75, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.05, 0.01, 0.01, 0.01]}

eps: 0.05

predicates:
  line:  {box: {px: [1, 9], py: [4.8, 5.2], pz: [0, 3]}}        # the power line (obstacle)
  pline: {box: {px: [1, 9], py: [4.7, 5.3], pz: [3.1, 4]}}      # the space over the line
  pole1: {box: {px: [1.6, 2.4], py: [4.6, 5.4], pz: [3.1, 3.7]}}
  pole2: {box: {px: [7.6, 8.4], py: [4.6, 5.4], pz: [3.1, 3.7]}}
  home:  {box: {px: [0, 1.5], py: [0, 1.5], pz: [0, 1.5]}}

formula: "G !line & F(pole1 & F pole2) & F G home"

execution: {controller: lqr, state_weight: 10, input_weight: 1, chance: closed_loop}
