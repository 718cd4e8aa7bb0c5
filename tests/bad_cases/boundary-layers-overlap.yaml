# expect: line=10 key=boundary_layers[0] message="this layer overlaps boundary_layers[1]"
# boundary layers: the layers round two close holes overlap
domain:
  outer: [[0, 0], [2, 0], [2, 1], [0, 1]]
  holes:
    - {circle: {center: [0.7, 0.5], radius: 0.25}}
    - {circle: {center: [1.3, 0.5], radius: 0.25}}
size: 0.05
boundary_layers:
  - {along: hole-1, first: 0.01, ratio: 1.2, count: 5}
  - {along: hole-2, first: 0.01, ratio: 1.2, count: 5}
