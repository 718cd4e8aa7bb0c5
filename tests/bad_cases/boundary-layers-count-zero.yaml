# expect: line=8 key=boundary_layers[0].count message="count must be at least 1"
# boundary layers: no rows
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
  holes: [{circle: {center: [0.5, 0.5], radius: 0.1}}]
size: 0.05
boundary_layers:
  - {along: hole-1, first: 0.002, ratio: 1.2, count: 0}
