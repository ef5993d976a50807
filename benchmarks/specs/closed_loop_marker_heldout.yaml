# Closed-loop benchmark, held out (issue 12, search-side noise margin): written before the
# margin was built and never tuned on. A planar double integrator (dt 0.25) with a steep
# state-dependent camera field: quartic in the distance to a marker at (5, 2), variance 0.0009
# at the marker and 0.3 (GPS) beyond about 0.6 from it. Read the marker (a small box around it,
# only reachable with the camera), never touch the pillar, and end parked far from the marker.
name: closed-loop-marker-heldout
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0002, 0.0002, 0.0006, 0.0006]}
  noise: {diagonal: ["min(0.3, 0.0009 + 4 * ((px - 5)^2 + (py - 2)^2)^2)",
                     "min(0.3, 0.0009 + 4 * ((px - 5)^2 + (py - 2)^2)^2)"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [8, 7, 2, 2]}
initial:
  mean: [0.5, 0.5, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  pillar: {box: {px: [2, 3], py: [0, 2.5]}}
  marker: {box: {px: [4.7, 5.3], py: [1.7, 2.3]}}
  park: {box: {px: [0, 2], py: [3.5, 6]}}
formula: "G !pillar & F marker & F G park"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop}
