# problem: the file ends inside a flow map
name: bad
duration: 30.0
start: {x: 0.0, y: 0.
