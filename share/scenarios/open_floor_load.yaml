# open_floor_load: a straight 10 m push on an open floor with a heavily loaded robot.
#
# The simulated robot's dynamics differ from the controller's model: phi1 and phi2 (the inertia
# terms of eq. 36) are 2.5 times the paper's Pioneer 3AT values, as for a robot carrying a load of
# about its own mass; the damping terms are unchanged. This is an illustrative load case, not an
# identified one (identify the real loaded robot with `phri identify`). It tests robustness of
# the dynamic compensation to model mismatch, and the effort of starting and stopping a heavy
# load. Units: metres, degrees, seconds.
name: open_floor_load
description: straight 10 m push, loaded robot (phi1, phi2 x 2.5), stop at the end
duration: 60.0
person_start_time: 1.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 10.0, y: 0.0, radius: 0.4, stop: true}

map: {}          # nothing within laser range

route:
  - [10.0, 0.0]

robot:
  phi: [1.018, 0.73425, -0.0287, 0.9979, -0.0004, 0.9865]   # paper's P3AT, phi1 and phi2 x 2.5

sensors:
  laser_noise_std: 0.01
