# expect: line=14 key=boundary_layers[0].edges[1] message="edge [2, 5] is not a boundary edge"
# boundary layers (explicit form): an edge inside the domain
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
    edges: [[1, 2], [2, 5]]
    ratio: 1.1
    count: 3
