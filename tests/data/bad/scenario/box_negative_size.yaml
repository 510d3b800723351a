# problem: a box with a negative size
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
map:
  boxes:
    - {center: [2.0, 0.5], size: [-0.5, 0.5]}
