# expect: line=3 key=domain message="missing key 'size'"
# drawing input: a drawing needs the size too
domain:
  file: part.dxf
