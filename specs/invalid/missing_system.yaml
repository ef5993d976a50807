# expect: system: missing required key
# no system section
name: invalid-example
initial:
  mean: [0, 0]
  covariance: {diagonal: [0.01, 0.01]}
eps: 0.05
predicates:
  goal: {box: {x: [4, 5]}}
  slow: {h: [0, 1], a: 0.5}
formula: "F goal & G slow"
