# Units suite, untuned (issue 25, item 2): written before the search's units were changed and
# never tuned on. Active perception in mixed units, as a user with a millimetre position
# sensor would write it: positions in mm, velocities in m/s, accelerations in m/s^2, dt 0.2 s.
# A radio beacon at (7000, 500) mm measures well near it (sd 30 mm) and poorly far away
# (sd 1 m); the goal at (7000, 2500) mm is 500 mm wide in py.
name: units-beacon-mm
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.2
  A: [[1, 0, 200, 0], [0, 1, 0, 200], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[20, 0], [0, 20], [0.2, 0], [0, 0.2]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [100, 100, 0.0004, 0.0004]}
  noise: {diagonal: ["900 + 1e6 * (1 - exp(-((px - 7000)^2 + (py - 500)^2) / 2e6))",
                     "900 + 1e6 * (1 - exp(-((px - 7000)^2 + (py - 500)^2) / 2e6))"]}
  input_bounds: {lower: [-1, -1], upper: [1, 1]}
  state_bounds: {lower: [-1000, -2000, -2, -2], upper: [9000, 5000, 2, 2]}
initial:
  mean: [0, 2500, 0, 0]
  covariance: {diagonal: [200000, 200000, 0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {px: [6500, 7500], py: [2250, 2750]}}
formula: "F goal"
