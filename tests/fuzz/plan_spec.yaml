# The fixed spec of fuzz_plan (tests/fuzz/fuzz_plan.cc, docs/fuzzing.md): small, so that a
# plan verifies fast, and with every path of `verify` that a plan file can steer: closed-loop
# chances under the expected noise (the plan must carry F, D, S~ and D~), state-dependent
# noise, box and half-space atoms, and a patrol formula whose plans need a loop.
name: fuzz-plan-patrol
system:
  states: [px, py]
  inputs: [ux, uy]
  dt: 1
  A: [[1, 0], [0, 1]]
  B: [[1, 0], [0, 1]]
  C: [[1, 0], [0, 1]]
  disturbance: {diagonal: [0.0004, 0.0004]}
  # The sensor is best on the line px = 1 between the two regions.
  noise: {diagonal: ["0.0004 + 0.01*(px-1)^2", "0.0004 + 0.01*(px-1)^2"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-5, -5], upper: [5, 5]}
initial:
  mean: [0, 0]
  covariance: {diagonal: [0.01, 0.01]}
eps: 0.05
predicates:
  a: {box: {px: [-1, 0.5], py: [-1, 1]}}
  b: {box: {px: [1.5, 3], py: [-1, 1]}}
  roof: {h: [0, 1], a: 2}
formula: "G roof & G F a & G F b"
execution: {controller: lqr, state_weight: 1, input_weight: 1, chance: closed_loop, noise: expected}
