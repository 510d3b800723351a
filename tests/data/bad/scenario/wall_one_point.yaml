# problem: a wall polyline of a single point
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
map:
  walls:
    - [[1.0, 1.0]]
