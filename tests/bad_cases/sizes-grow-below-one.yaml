# expect: line=7 key=sizes[0].grow message="grow must be at least 1" message="got 0.9"
# sizes: grow below 1 would make the size shrink away from the entry
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
size: 0.1
sizes:
  - {inside: {box: [[0, 0], [0.2, 0.2]]}, size: 0.02, grow: 0.9}
