# problem: a negative push strength
name: bad
push_strength: -60.0
