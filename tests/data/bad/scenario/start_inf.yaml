# problem: start.y is infinite
name: bad
duration: 30.0
start: {x: 0.0, y: .inf}
route:
  - [3.0, 0.0]
