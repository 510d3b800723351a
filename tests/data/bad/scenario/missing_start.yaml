# problem: no start section
name: bad
duration: 30.0
route:
  - [3.0, 0.0]
