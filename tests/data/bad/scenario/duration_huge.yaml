# problem: a duration of 32 000 years
name: bad
duration: 1.0e12
start: {x: 0.0, y: 0.0}
route:
  - [3.0, 0.0]
