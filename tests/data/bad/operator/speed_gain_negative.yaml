# problem: a negative gain
name: bad
speed_gain: -150.0
