# problem: 120 deg of bar travel
name: bad
max_bar_angle_deg: 120.0
