# expect: line=12 key=boundary_layers[1].along message="where the boundary runs straight on" message="the same first, ratio and count"
# boundary layers: two layers meet where the wall runs straight on, with different rows
domain:
  outer:
    - {line: [[0, 0], [1, 0]], name: left-half}
    - {line: [[1, 0], [2, 0]], name: right-half}
    - [2, 1]
    - [0, 1]
size: 0.05
boundary_layers:
  - {along: left-half, first: 0.002, ratio: 1.2, count: 6}
  - {along: right-half, first: 0.003, ratio: 1.2, count: 6}
