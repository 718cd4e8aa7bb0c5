# expect: line=8 key=sizes[0].size message="size must be positive, got -0.01"
# sizes: an entry's size must be positive
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
size: 0.1
sizes:
  - near: outer
    size: -0.01
