# problem: a person who never pushes
name: bad
speed_gain: 0.0
feedforward: 0.0
