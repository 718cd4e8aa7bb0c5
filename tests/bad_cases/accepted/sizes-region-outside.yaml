# expect: exit=0 warning="{file}:7: sizes[0]: the circle lies outside the domain; it sets sizes inside only through its growth"
# a sizes region outside the domain is a warning: it still grades the inside
domain:
  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]
size: 0.25
sizes:
  - {inside: {circle: {center: [2, 0.5], radius: 0.2}}, size: 0.05}
