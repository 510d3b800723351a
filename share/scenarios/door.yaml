# door: walk down a 2 m hallway and through a standard 0.9 m door, then stop in the room.
#
# The door is 0.2 m left of the hallway's centre line, so the person has to line the robot up.
# A 0.5 m wide robot leaves 0.2 m each side in the opening: with the Gaussian zone the door frame
# beside the robot barely slows it (Fig. 16-17); without it the frame brakes hard.
# Units: metres, degrees, seconds. Copy and edit freely.
name: door
description: 2 m hallway, 0.9 m door slightly off the centre line, stop in the room
duration: 60.0
person_start_time: 1.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 7.0, y: 0.2, radius: 0.4, stop: true}   # come to rest in the room

map:
  walls:
    - [[5.0, -1.0], [-1.0, -1.0], [-1.0, 1.0], [5.0, 1.0]]     # the hallway
    - [[5.1, -2.0], [9.0, -2.0], [9.0, 2.5], [5.1, 2.5]]      # the room
  boxes:
    # Wall with the door, 0.1 m thick; the opening spans y = -0.25 ... 0.65.
    - {name: door_right, center: [5.05, -1.125], size: [0.1, 1.75]}
    - {name: door_left, center: [5.05, 1.575], size: [0.1, 1.85]}

route:
  - [3.6, 0.2]     # line up with the door
  - [5.6, 0.2]     # through it
  - [7.0, 0.2]     # stop here

sensors:
  laser_noise_std: 0.01
