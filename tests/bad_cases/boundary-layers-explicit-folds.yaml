# expect: line=18 key=boundary_layers[0] message="folds near" message="make it thinner"
# boundary layers (explicit form): a layer grown into the square hole [0.25, 0.75]^2, thicker than half its width
divisions: 4
points:
  1: [0, 0]
  2: [1, 0]
  3: [1, 1]
  4: [0, 1]
  5: [0.5, 0.5]
rings:
  - n1: [1, 2, 3, 4]
    n2: [2, 3, 4, 1]
    n3: 5
    N3: [6, 7, 8, 9]
    N4: [7, 8, 9, 6]
    layers: 2
boundary_layers:
  - edges: [[6, 7], [7, 8], [8, 9], [9, 6]]
    first: 0.1
    ratio: 1.0
    count: 3
