# An L-shaped bracket drawn in CAD (bracket.dxf, made by make_bracket.py):
# the outline, three bolt holes, a slot and an elliptical lightening hole,
# each on its own layer; every layer becomes a boundary set.
domain:
  file: bracket.dxf          # relative to this file
  dxf_layers: [Outline, Bolt holes, Slot, Lightening]   # optional: the layers to mesh
  # units: m                 # optional: scale from $INSUNITS (mm here) into metres
  # tolerance: 1.0e-6        # optional: ends closer than this are one point
size: 2                      # element edge length, in the drawing's units (mm)
