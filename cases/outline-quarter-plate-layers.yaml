# Quarter of a square plate with a central circular hole, from its outline,
# with a boundary layer on the hole: 8 graded rows (first 0.0025 = size / 20,
# ratio 1.2) on concentric circles, ending cleanly on the symmetry lines.
# Outline input with boundary_layers (docs/case-format.md, "Boundary layers").
# expect: holes=0 area=1-pi*0.3**2/4 area_rtol=1e-3
name: outline-quarter-plate-layers
domain:
  outer:
    - {line: [[0.3, 0], [1, 0]], name: bottom}
    - {line: [[1, 0], [1, 1]], name: right}
    - {line: [[1, 1], [0, 1]], name: top}
    - {line: [[0, 1], [0, 0.3]], name: left}
    - {arc: {center: [0, 0], radius: 0.3, start: 90, end: 0}, name: hole}
size: 0.05
boundary_layers:
  - {along: hole, first: 0.0025, ratio: 1.2, count: 8}
