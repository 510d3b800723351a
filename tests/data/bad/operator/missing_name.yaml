# problem: no name
preferred_speed: 0.5
