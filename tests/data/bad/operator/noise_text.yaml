# problem: text in a number
name: bad
force_noise_std: low
