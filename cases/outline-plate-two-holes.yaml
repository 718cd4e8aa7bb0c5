# A 2 x 1 plate with a circular and a square hole, from its outline alone
# (the example of the outline issue); the outer loop is given clockwise and
# is turned round.
# Outline input (docs/case-format.md, "Outline input").
# expect: holes=2 area=2-pi*0.2**2-0.4**2 area_rtol=1e-3
name: outline-plate-two-holes
domain:
  outer: [[0, 0], [0, 1], [2, 1], [2, 0]]
  holes:
    - circle: {center: [0.5, 0.5], radius: 0.2}
      name: round-hole
    - loop: [[1.3, 0.3], [1.7, 0.3], [1.7, 0.7], [1.3, 0.7]]
      name: square-hole
size: 0.04
# the outline defaults' light smoothing, keeping every quad's shortest side at
# least a fifth of its longest (the default floor is a tenth)
smooth: {sweeps: 1, polish: 1, side_ratio: 0.2}
