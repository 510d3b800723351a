# problem: a route without waypoints
name: bad
duration: 30.0
start: {x: 0.0, y: 0.0}
route: []
