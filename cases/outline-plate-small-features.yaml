# A 2 x 1 plate with features far below its element size: a chamfer of
# 0.005 at one corner, a pin hole of radius 0.015 and a slot 0.015 above the
# bottom edge, at size 0.06 (coarse spacing 0.12).  The outline's feature
# sizes grade the coarse triangulation down to each (auto_sizes, on by
# default; docs/case-format.md, "Sizes from the outline").
# Outline input (docs/case-format.md, "Outline input").
# expect: holes=2 area=2-0.005**2/2-pi*0.015**2-0.4*0.185 area_rtol=1e-3
name: outline-plate-small-features
domain:
  outer:
    - {line: [[0, 0], [2, 0]], name: bottom}
    - {line: [[2, 0], [2, 0.995]], name: right}
    - {line: [[2, 0.995], [1.995, 1]], name: chamfer}
    - {line: [[1.995, 1], [0, 1]], name: top}
    - {line: [[0, 1], [0, 0]], name: left}
  holes:
    - circle: {center: [0.4, 0.6], radius: 0.015}
      name: pin
    - loop: [[0.8, 0.015], [1.2, 0.015], [1.2, 0.2], [0.8, 0.2]]
      name: slot
size: 0.06
