# crash_attempt: the paper's deliberate crash (Fig. 9d) at its worst: the person steers straight at
# a wall 4 m ahead and keeps pushing. Use it with share/operators/full_strength.yaml (a push up to
# the force sensor's full range, 100 N, who never gives up):
#   phri simulate --preset paper --scenario crash_attempt --operator full_strength ...
# With the safety layers (anti-windup, obstacle authority, collision monitor) the robot stops with
# the monitor's margin left; with --preset paper_literal it hits the wall (docs/safety.md).
# Units: metres, degrees, seconds. Copy and edit freely.
name: crash_attempt
description: steer straight at a wall 4 m ahead and push with full strength, never giving up
duration: 20.0
person_start_time: 1.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 10.0, y: 0.0, radius: 0.2}   # behind the wall: never reached

map:
  walls:
    - [[4.25, -3.0], [4.25, 3.0]]   # the robot's front edge starts 4 m from it

route:
  - [10.0, 0.0]    # straight through the wall

sensors:
  laser_noise_std: 0.01
