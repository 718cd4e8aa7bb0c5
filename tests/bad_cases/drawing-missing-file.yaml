# expect: line=3 key=domain message="missing key 'file'"
# drawing input: dxf_layers without the drawing
domain:
  dxf_layers: [Outline]
size: 2
