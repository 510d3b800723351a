# problem: duration is text
name: bad
duration: long
start: {x: 0.0, y: 0.0}
route:
  - [3.0, 0.0]
