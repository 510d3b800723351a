# problem: name is a map
name: {first: a}
