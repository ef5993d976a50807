# Units suite, untuned (issue 25, item 2): written before the search's units were changed and
# never tuned on. A ground vehicle in the units of a map: positions in km, velocities in m/s,
# accelerations in m/s^2, dt 1 s, GPS with sd 5 m. It must reach a depot 100 m wide around a
# lake, and stay off the lake.
name: units-reach-km
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 1.0
  A: [[1, 0, 0.001, 0], [0, 1, 0, 0.001], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.0005, 0], [0, 0.0005], [1, 0], [0, 1]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [1e-6, 1e-6, 0.01, 0.01]}
  noise: {diagonal: [2.5e-5, 2.5e-5]}
  input_bounds: {lower: [-2, -2], upper: [2, 2]}
  state_bounds: {lower: [0, 0, -15, -15], upper: [1.2, 1.0, 15, 15]}
initial:
  mean: [0.05, 0.05, 0, 0]
  covariance: {diagonal: [1e-4, 1e-4, 1, 1]}
eps: 0.05
predicates:
  lake: {box: {px: [0.3, 0.8], py: [0.0, 0.6]}}
  depot: {box: {px: [1.0, 1.1], py: [0.1, 0.2]}}
formula: "G !lake & F depot"
