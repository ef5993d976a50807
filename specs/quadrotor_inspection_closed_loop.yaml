# The quadrotor inspection task under closed-loop chances on the expected noise
# (docs/closed_loop.md, "Expected noise"): the chances are certified for the true state under
# the spec's LQR controller, on N(m, S~ + D~), the covariance of the recursions with the camera
# noise taken as its expectation along the true state (execution.noise: expected; with W at the
# nominal means the pairs that S + D certifies on a descent into the camera field fail when
# flown: quadrotor_inspection_closed_loop_nominal.yaml). Against that spec the camera field is
# half as steep (the expected noise of the steeper field leaves the pole boxes out of reach on
# 3 of 10 seeds), the pole boxes are 0.8 wide in px instead of 0.6 and the home box is [0, 2]^3
# instead of [0, 1.5]^3 (the leg from pole1 to pole2 and the return were the slow parts); the
# rest is that spec's (against quadrotor_inspection_both.yaml: the camera centred at the pole
# tops, wider pole boxes, state weight 10, initial covariance 0.05 per position axis). GPS alone
# leaves a closed-loop position sd of 0.318; the pole boxes (0.6 in pz) need below 0.182:
# active perception is still needed.
name: quadrotor-inspection-closed-loop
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
  # GPS variance 0.25; the camera is best at the pole tops (y = 5, z = 3.4), floor 0.02^2.
  noise: {diagonal: ["min(0.25, 0.5*((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, 0.5*((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)",
                     "min(0.25, 0.5*((py-5)^2 + (pz-3.4)^2)^2 + 0.0004)"]}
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
  home:  {box: {px: [0, 2], py: [0, 2], pz: [0, 2]}}

formula: "G !line & F(pole1 & F pole2) & F G home"

execution: {controller: lqr, state_weight: 10, input_weight: 1, chance: closed_loop, noise: expected}
