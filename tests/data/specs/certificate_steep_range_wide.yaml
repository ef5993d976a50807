# A variant of benchmarks/specs/certificate/steep_range.yaml (issue 24, class 1: a steep, uncapped
# range channel on top of GPS) made after the statistical certificate, for
# synthesis_statistical_certificate_test: GPS variance 0.16, the channel 0.0004 + 3 (py - 4)^2, the
# target 0.7 wide in py. On seed 5 the plan of the code without the check fails a relied pair
# when flown, and the loop's second plan passes.
name: cert-steep-range-wide
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 0.2, 0], [0, 1, 0, 0.2], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.02, 0], [0, 0.02], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [0.0001, 0.0001, 0.0004, 0.0004]}
  noise: {diagonal: ["0.16", "0.16", "0.0004 + 3 * (py - 4)^2"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1, -1, -2, -2], upper: [8, 6, 2, 2]}
initial:
  mean: [0, 0, 0, 0]
  covariance: {diagonal: [0.05, 0.05, 0.01, 0.01]}
eps: 0.05
predicates:
  wall: {box: {px: [2.5, 3.5], py: [-1, 2.5]}}
  target: {box: {px: [5, 6.5], py: [3.65, 4.35]}}
  dock: {box: {px: [-0.5, 1.5], py: [-1, 1]}}
formula: "G !wall & F target & F G dock"
execution: {controller: lqr, state_weight: 5, input_weight: 1, chance: closed_loop, noise: expected}
