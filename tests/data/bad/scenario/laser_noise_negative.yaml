# problem: negative noise
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
route:
  - [3.0, 0.0]
sensors:
  laser_noise_std: -0.01
