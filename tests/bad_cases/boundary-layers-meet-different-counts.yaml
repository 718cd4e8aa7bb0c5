# expect: line=13 key=boundary_layers[1].count message="this layer (4 rows) meets boundary_layers[0] (6 rows) at (1, 1), a corner of 270 degrees" message="give both the same count"
# boundary layers: two layers meet at a concave corner (one miter column) with different counts
domain:
  outer:
    - [0, 0]
    - [2, 0]
    - {line: [[2, 1], [1, 1]], name: step}
    - {line: [[1, 1], [1, 2]], name: riser}
    - [0, 2]
size: 0.05
boundary_layers:
  - {along: step, first: 0.002, ratio: 1.2, count: 6}
  - {along: riser, first: 0.003, ratio: 1.1, count: 4}
