# problem: start.heading (a typo of heading_deg)
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading: 90.0}
route:
  - [3.0, 0.0]
