# expect: line=8 key=boundary_layers[0].first message="first (the thickness of the row on the wall) must be positive"
# boundary layers: first row of no thickness
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
  holes: [{circle: {center: [0.5, 0.5], radius: 0.1}}]
size: 0.05
boundary_layers:
  - {along: hole-1, first: 0, ratio: 1.2, count: 6}
