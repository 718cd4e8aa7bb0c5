# expect: line=7 key=boundary_layers[0].edges message="'edges' belongs to explicit cases"
# boundary layers: the explicit form's edges in an outline case
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
size: 0.05
boundary_layers:
  - {edges: [[1, 2]], first: 0.002, ratio: 1.2, count: 6}
