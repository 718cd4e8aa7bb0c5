# expect: line=4 key=domain.file message="part.step: not a DXF or SVG drawing"
# drawing input: a file that is neither DXF nor SVG
domain:
  file: part.step
size: 2
