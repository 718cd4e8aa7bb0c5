# expect: line=9 key=boundary_layers[0].along message="unknown boundary 'pin'" message="known names: outer, hole-1, bottom"
# boundary layers: along names a boundary that does not exist
domain:
  outer: [{line: [[0, 0], [1, 0]], name: bottom}, [1, 1], [0, 1]]
  holes:
    - {circle: {center: [0.5, 0.5], radius: 0.1}}
size: 0.05
boundary_layers:
  - {along: pin, first: 0.002, ratio: 1.2, count: 6}
