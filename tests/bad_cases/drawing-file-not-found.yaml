# expect: line=4 key=domain.file message="no-such-part.dxf: no such file"
# drawing input: the drawing does not exist (paths are relative to the case file)
domain:
  file: no-such-part.dxf
size: 2
