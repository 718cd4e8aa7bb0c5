# expect: line=17 key=boundary_layers[1].edges message="this layer overlaps boundary_layers[0]: both follow the boundary at (0.5, 0)"
# boundary layers (explicit form): one edge in two layers
divisions: 4
points:
  1: [0, 0]
  2: [1, 0]
  3: [1, 1]
  4: [0, 1]
  5: [0.5, 0.5]
fans:
  - {center: 5, loop: [1, 2, 3, 4]}
boundary_layers:
  - first: 0.01
    edges: [[1, 2]]
    ratio: 1.1
    count: 3
  - {first: 0.01, edges: [[2, 1]], ratio: 1.1, count: 3}
