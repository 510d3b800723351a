# problem: body_mass is not a profile key
name: bad
body_mass: 70.0
