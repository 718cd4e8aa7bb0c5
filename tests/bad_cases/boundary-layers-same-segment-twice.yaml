# expect: line=8 key=boundary_layers[1].along message="this layer overlaps boundary_layers[0]" message="both follow segment 0 of domain.outer"
# boundary layers: two layers on one segment (the outer loop holds 'bottom')
domain:
  outer: [{line: [[0, 0], [1, 0]], name: bottom}, [1, 1], [0, 1]]
size: 0.05
boundary_layers:
  - {along: outer, first: 0.002, ratio: 1.2, count: 6}
  - {along: bottom, first: 0.002, ratio: 1.2, count: 6}
