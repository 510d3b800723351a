# problem: a waypoint with three coordinates
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0}
route:
  - [3.0, 0.0, 1.0]
