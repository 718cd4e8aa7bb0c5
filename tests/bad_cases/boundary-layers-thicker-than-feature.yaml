# expect: line=8 key=boundary_layers[0] message="thicker than the feature it sits in" message="lies outside"
# boundary layers: a layer round the hole thicker than the gap to the outer wall
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
  holes: [{circle: {center: [0.5, 0.5], radius: 0.3}}]
size: 0.05
boundary_layers:
  - {along: hole-1, first: 0.05, ratio: 1.2, count: 6}
