# Units suite, untuned (issue 25, item 2): written before the search's units were changed and
# never tuned on. Stepping stones in centimetres (positions in cm, velocities in cm/s,
# accelerations in cm/s^2, dt 0.25 s): five stones 80 cm wide that overlap by 10 cm, to a goal.
name: units-stones-cm
system:
  states: [px, py, vx, vy]
  inputs: [ax, ay]
  dt: 0.25
  A: [[1, 0, 0.25, 0], [0, 1, 0, 0.25], [0, 0, 1, 0], [0, 0, 0, 1]]
  B: [[0.03125, 0], [0, 0.03125], [0.25, 0], [0, 0.25]]
  C: [[1, 0, 0, 0], [0, 1, 0, 0]]
  disturbance: {diagonal: [1, 1, 4, 4]}
  noise: {diagonal: [100, 100]}
  input_bounds: {lower: [-100, -100], upper: [100, 100]}
  state_bounds: {lower: [0, 0, -150, -150], upper: [700, 700, 150, 150]}
initial:
  mean: [40, 40, 0, 0]
  covariance: {diagonal: [25, 25, 1, 1]}
eps: 0.05
predicates:
  s1: {box: {px: [0, 80], py: [0, 80]}}
  s2: {box: {px: [70, 150], py: [40, 120]}}
  s3: {box: {px: [140, 220], py: [100, 180]}}
  s4: {box: {px: [210, 290], py: [160, 240]}}
  s5: {box: {px: [280, 360], py: [200, 280]}}
  goal: {box: {px: [350, 430], py: [230, 310]}}
formula: "(s1 | s2 | s3 | s4 | s5) U goal"
