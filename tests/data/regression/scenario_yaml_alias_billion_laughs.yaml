# Nested YAML aliases: 10 points repeated 10^11 times once expanded.
name: laughs
duration: 10.0
start: {x: 0.0, y: 0.0, heading_deg: 0.0}
goal: {x: 3.0, y: 0.0, radius: 0.4}
route: [[3.0, 0.0]]
map:
  walls:
    - &a [[0, 1], [1, 1], [2, 1], [3, 1], [4, 1], [5, 1], [6, 1], [7, 1], [8, 1], [9, 1]]
    - &b1 [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
    - &b2 [*b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1, *b1]
    - &b3 [*b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2, *b2]
    - &b4 [*b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3, *b3]
    - &b5 [*b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4, *b4]
    - &b6 [*b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5, *b5]
    - &b7 [*b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6, *b6]
    - &b8 [*b7, *b7, *b7, *b7, *b7, *b7, *b7, *b7, *b7, *b7]
    - &b9 [*b8, *b8, *b8, *b8, *b8, *b8, *b8, *b8, *b8, *b8]
    - &b10 [*b9, *b9, *b9, *b9, *b9, *b9, *b9, *b9, *b9, *b9]
    - &b11 [*b10, *b10, *b10, *b10, *b10, *b10, *b10, *b10, *b10, *b10]
