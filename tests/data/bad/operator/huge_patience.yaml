# problem: 30 years of patience
name: bad
patience: 1.0e9
