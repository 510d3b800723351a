# problem: an obstacle with a negative radius
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
map:
  circles:
    - {center: [2.0, 0.5], radius: -0.3}
