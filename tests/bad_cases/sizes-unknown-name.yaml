# expect: line=9 key=sizes[1].near message="unknown boundary name 'hole-2'" message="known names: hole, outer, hole-1"
# sizes: near names a loop the outline does not have (the message lists the known names)
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
  holes: [{circle: {center: [0.5, 0.5], radius: 0.2}, name: hole}]
size: 0.1
sizes:
  - {near: hole, size: 0.01}
  - {near: hole-2, size: 0.01}
