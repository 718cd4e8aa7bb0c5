# expect: exit=0
# boundary layers: ratio 1 (uniform rows) and a single row are valid; 'along' may list names
domain:
  outer:
    - {line: [[0, 0], [1, 0]], name: bottom}
    - {line: [[1, 0], [1, 1]], name: right}
    - [0, 1]
size: 0.05
boundary_layers:
  - {along: [bottom, right], first: 0.01, ratio: 1, count: 1}
