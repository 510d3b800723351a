# problem: no lag at all
name: bad
reaction_time: 0.0
