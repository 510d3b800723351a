# cluttered: a furnished 10 m x 6 m room crossed in a slalom between three partitions, with a
# pillar, a chair and a table narrowing each passage to 1.1-1.75 m.
#
# Obstacles are ahead or beside the robot most of the time, so f_N and f_T are rarely zero; a
# tuner can use this scenario to check that comfort-oriented gains do not cost clearance.
# Units: metres, degrees, seconds. Copy and edit freely.
name: cluttered
description: slalom between partitions, pillar, chair and table; stop at the far corner
duration: 120.0
person_start_time: 1.0
start: {x: 0.8, y: 0.8, heading_deg: 60.0}
goal: {x: 9.0, y: 1.4, radius: 0.4, stop: true}

map:
  walls:
    - [[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0], [0.0, 0.0]]
  boxes:
    - {name: partition1, center: [2.5, 1.5], size: [0.8, 3.0]}   # from the bottom wall
    - {name: partition2, center: [5.0, 4.5], size: [0.8, 3.0]}   # from the top wall
    - {name: partition3, center: [7.5, 1.5], size: [0.8, 3.0]}   # from the bottom wall
    - {name: table, center: [7.5, 4.6], size: [1.0, 0.7], angle_deg: 20.0}
  circles:
    - {name: pillar, center: [2.5, 4.6], radius: 0.3}
    - {name: chair, center: [5.0, 1.0], radius: 0.25}
    - {name: plant, center: [0.6, 5.3], radius: 0.35}
  polygons:
    - {name: sofa, points: [[9.2, 4.4], [9.9, 4.4], [9.9, 5.9], [9.2, 5.9]]}

route:
  - {point: [1.2, 3.25], radius: 0.3}   # up the left side first, then across
  - [2.5, 3.65]    # over partition 1, under the pillar (1.3 m passage)
  - [3.6, 3.0]
  - [4.0, 2.2]
  - [5.0, 2.1]     # under partition 2, over the chair (1.75 m passage)
  - [6.2, 2.4]
  - {point: [6.8, 3.55], radius: 0.3}   # line up with the narrow passage
  - {point: [7.5, 3.6], radius: 0.3}    # over partition 3, under the table (1.1 m passage)
  - {point: [8.3, 3.55], radius: 0.3}
  - [9.0, 2.3]
  - [9.0, 1.4]     # stop here

sensors:
  laser_noise_std: 0.01
