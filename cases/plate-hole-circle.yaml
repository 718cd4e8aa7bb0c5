# The quarter plate of the CalculiX example with a true circular hole, from
# its outline alone: [0, 1]^2 (W = 1, a 2 x 2 plate) minus the quarter disc of
# radius a = 0.2 about the origin, uniform size 0.04.  Converged reference
# for this geometry (circular hole, L/W = 1): Kt = sigma_xx(0, a) = 3.3606
# (README, "The plate with a hole"); the polygonal cases/plate-hole-quarter.yaml
# converges to 3.111 instead.  plate-hole-circle-graded.yaml grades it.
# Outline input (docs/case-format.md, "Outline input").
# expect: holes=0 area=1-pi*0.2**2/4 area_rtol=1e-3
name: plate-hole-circle
domain:
  outer:
    - {line: [[0.2, 0], [1, 0]], name: bottom}
    - {line: [[1, 0], [1, 1]], name: right}
    - {line: [[1, 1], [0, 1]], name: top}
    - {line: [[0, 1], [0, 0.2]], name: left}
    - {arc: {center: [0, 0], radius: 0.2, start: 90, end: 0}, name: hole}
nodes: {hole-top: [0, 0.2]}
size: 0.04
