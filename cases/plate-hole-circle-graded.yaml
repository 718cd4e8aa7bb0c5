# The true-circle quarter plate of plate-hole-circle.yaml (W = 1, a = 0.2)
# graded to the hole: size 0.02 at the arc, growing by at most 1.2 per
# element away from it, up to 0.1 (docs/case-format.md, "Local sizes").
# With CalculiX (examples/calculix_plate_hole.py --compare) it gives Kt
# within 0.5 % of the converged 3.3606 with a quarter of the elements of the
# uniform size 0.04 (README, "The plate with a hole").
# Outline input (docs/case-format.md, "Outline input", "Local sizes").
# expect: holes=0 area=1-pi*0.2**2/4 area_rtol=1e-3
name: plate-hole-circle-graded
domain:
  outer:
    - {line: [[0.2, 0], [1, 0]], name: bottom}
    - {line: [[1, 0], [1, 1]], name: right}
    - {line: [[1, 1], [0, 1]], name: top}
    - {line: [[0, 1], [0, 0.2]], name: left}
    - {arc: {center: [0, 0], radius: 0.2, start: 90, end: 0}, name: hole}
nodes: {hole-top: [0, 0.2]}
size: 0.1
sizes:
  - {near: hole, size: 0.02, grow: 1.2}
