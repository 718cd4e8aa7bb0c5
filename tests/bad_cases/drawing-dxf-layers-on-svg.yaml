# expect: line=5 key=domain.dxf_layers message="dxf_layers chooses the layers of a DXF drawing"
# drawing input: dxf_layers for an SVG
domain:
  file: part.svg
  dxf_layers: [outline]
size: 2
