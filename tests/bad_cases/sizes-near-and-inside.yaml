# expect: line=7 key=sizes[0] message="exactly one of 'near'"
# sizes: an entry gives either near or inside
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
size: 0.1
sizes:
  - {near: outer, inside: {circle: {center: [0.5, 0.5], radius: 0.1}}, size: 0.02}
