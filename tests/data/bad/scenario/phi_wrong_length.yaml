# problem: phi needs six numbers
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
robot:
  phi: [0.4, 0.3, 0.0]
