# problem: start.x is NaN
name: bad
duration: 30.0
start: {x: .nan, y: 0.0}
route:
  - [3.0, 0.0]
