# A 100 x 60 plate with an elliptical hole (rx 20, ry 10) from an SVG drawing:
# the ellipse is one flattened curve. A graded boundary layer (5 rows, first
# 0.2, ratio 1.3) follows it: its wall nodes on the curve, its rows along the
# curve's normals. Outline input with boundary_layers (docs/case-format.md,
# "Boundary layers").
# expect: holes=1 area=6000-pi*200 area_rtol=3e-3
name: outline-ellipse-hole-layers
domain: {file: outline-ellipse-hole-layers.svg}
size: 6
boundary_layers:
  - {along: hole, first: 0.2, ratio: 1.3, count: 5}
