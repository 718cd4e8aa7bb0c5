# Quarter of a square plate with a central circular hole, from its outline,
# with two boundary layers that meet: 4 rows on the hole's arc and 3 on the
# bottom symmetry line, joined at (0.3, 0) by a corner block of 4 x 3 quads.
# Outline input with boundary_layers (docs/case-format.md, "Boundary layers",
# "Corners").
# expect: holes=0 area=1-pi*0.3**2/4 area_rtol=1e-3
name: outline-quarter-plate-two-layers
domain:
  outer:
    - {line: [[0.3, 0], [1, 0]], name: bottom}
    - {line: [[1, 0], [1, 1]], name: right}
    - {line: [[1, 1], [0, 1]], name: top}
    - {line: [[0, 1], [0, 0.3]], name: left}
    - {arc: {center: [0, 0], radius: 0.3, start: 90, end: 0}, name: hole}
size: 0.1
boundary_layers:
  - {along: hole, first: 0.005, ratio: 1.2, count: 4}
  - {along: bottom, first: 0.004, ratio: 1.3, count: 3}
