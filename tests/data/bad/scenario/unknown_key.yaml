# problem: unknown top-level key (line 7)
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
speed_limit: 1.0
