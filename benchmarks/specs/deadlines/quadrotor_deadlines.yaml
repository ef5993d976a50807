# specs/quadrotor_inspection.yaml with deadlines (issue 27 benchmark): pole 1 within 150 steps (30 s),
# pole 2 within 300 (60 s), plus the untimed rest of the task.
# The paper's example (section V): inspect the tops of two poles on a power line and return
# home. GPS alone leaves a steady-state position deviation of about 0.21; the pole boxes
# need below about 0.12, so the quadrotor must first fly over the line, where the camera
# localizes it, before it can certify a visit to a pole: active perception.
name: quadrotor-inspection-deadlines
description: >
  Staying away from the power line, take pictures of the top of two poles and return to the
  charging station (paper formula: pole1 or the space over the line until pole2).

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
  noise: {diagonal: ["min(0.25, (py-5)^4 + (pz-3)^4 + 0.0004)",
                     "min(0.25, (py-5)^4 + (pz-3)^4 + 0.0004)",
                     "min(0.25, (py-5)^4 + (pz-3)^4 + 0.0004)"]}
  input_bounds: {lower: [-1, -1, -1], upper: [1, 1, 1]}
  state_bounds: {lower: [-1, -1, 0, -2, -2, -2], upper: [11, 11, 6, 2, 2, 2]}

initial:
  mean: [0.75, 0.75, 0.75, 0, 0, 0]
  covariance: {diagonal: [0.25, 0.25, 0.25, 0.01, 0.01, 0.01]}

eps: 0.05

predicates:
  line:  {box: {px: [1, 9], py: [4.8, 5.2], pz: [0, 3]}}        # the power line (obstacle)
  pline: {box: {px: [1, 9], py: [4.7, 5.3], pz: [3.1, 4]}}      # the space over the line
  pole1: {box: {px: [1.8, 2.2], py: [4.7, 5.3], pz: [3.2, 3.6]}}
  pole2: {box: {px: [7.8, 8.2], py: [4.7, 5.3], pz: [3.2, 3.6]}}
  home:  {box: {px: [0, 1.5], py: [0, 1.5], pz: [0, 1.5]}}

formula: "G !line & F[0,150] pole1 & F[0,300] pole2 & F((pole1 | pline) U pole2) & F G home"
