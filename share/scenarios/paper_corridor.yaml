# paper_corridor: the experiment of Leica et al., section 5 (Fig. 9-10), rebuilt as a map.
#
# A person guides the robot along a 2 m wide corridor, past a first obstacle (a cabinet against
# the left wall, passed alongside), round a left corner, into a second obstacle that the person
# deliberately steers at (the route runs through it: the obstacle avoidance must stop the robot
# before contact; after `patience` seconds the person takes the detour beside it), and through a
# standard 0.9 m door into a room. About 60 s at a walking pace. Dimensions are read off the
# paper's sketch and photos, not measured: they reproduce the sequence and timing of Fig. 13-17
# (force at t = 3 s, first obstacle, corner, second obstacle, door).
#
# Units: metres, degrees, seconds. World frame: x along the first corridor, y to its left.
# Copy this file and edit it to make a new scenario; `phri simulate --scenario FILE` takes it.
name: paper_corridor
description: corridor, obstacle passed alongside, corner, obstacle steered into, 0.9 m door
duration: 120.0            # [s] time limit
person_start_time: 3.0     # [s] the person starts pushing (Fig. 13: f_H appears at t = 3 s)
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 10.0, y: 10.5, radius: 0.5}   # inside the room behind the door

map:
  walls:                   # polylines [[x, y], ...], zero thickness
    - [[-1.0, 1.0], [-1.0, -1.0], [11.0, -1.0], [11.0, 9.0]]   # back wall, right wall, outer corner
    - [[-1.0, 1.0], [9.0, 1.0], [9.0, 9.0]]                    # left wall, inner corner
    - [[8.5, 9.1], [8.5, 12.5], [11.5, 12.5], [11.5, 9.1]]     # the room behind the door
  boxes:
    # The wall with the door: 0.1 m thick, opening 0.9 m wide between x = 9.55 and 10.45.
    - {name: door_left, center: [9.025, 9.05], size: [1.05, 0.1]}
    - {name: door_right, center: [10.975, 9.05], size: [1.05, 0.1]}
    # First obstacle: a cabinet 1.5 m x 0.65 m against the left wall; 1.35 m free beside it.
    - {name: obstacle1, center: [4.75, 0.675], size: [1.5, 0.65]}
  circles:
    # Second obstacle: a bin 0.5 m across in the second corridor, the one the person steers into.
    - {name: obstacle2, center: [9.7, 5.0], radius: 0.25}

route:                     # waypoints the person walks to, in order
  - [3.0, -0.35]           # move right, to pass the cabinet
  - [6.5, -0.35]           # alongside the cabinet
  - [10.0, 0.0]            # the corner
  - [10.0, 2.0]            # up the second corridor
  - {point: [9.7, 6.0], steer_into: true}   # straight through the bin: the deliberate crash test
  - {point: [10.55, 4.9], radius: 0.3}   # detour: into the 1.05 m gap right of the bin
  - {point: [10.5, 5.6], radius: 0.3}    # beside it
  - [10.4, 6.6]            # past the bin
  - [10.0, 8.2]            # line up with the door
  - [10.0, 9.8]            # through the door
  - [10.0, 10.6]           # stop in the room

robot:
  footprint: {length: 0.5, width: 0.5}   # Pioneer 3AT, about 0.51 m x 0.50 m
sensors:
  laser_noise_std: 0.01    # [m] range noise (SICK LMS-class scanners: about 1 cm)
