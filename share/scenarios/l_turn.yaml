# l_turn: a narrow (1.5 m) corridor with a 90-degree right turn.
#
# Tests heading tracking (theta error at the corner, Fig. 15) and the side walls: in a 1.5 m
# corridor a 0.5 m robot has 0.5 m each side, so the walls sit inside the default 1 m repulsion
# zone all the way. Units: metres, degrees, seconds.
name: l_turn
description: 1.5 m corridor, 6 m straight, right turn, 5 m straight
duration: 90.0
person_start_time: 1.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 6.75, y: -5.5, radius: 0.4}

map:
  walls:
    - [[-0.75, 0.75], [7.5, 0.75], [7.5, -6.5]]            # outer wall (left, then ahead)
    - [[-0.75, 0.75], [-0.75, -0.75], [6.0, -0.75], [6.0, -6.5]]   # back wall, inner wall

route:
  - {point: [6.4, 0.0], radius: 0.3}   # walk on to the corner before turning
  - [6.75, -1.5]   # round it
  - [6.75, -3.5]
  - [6.75, -5.9]

sensors:
  laser_noise_std: 0.01
