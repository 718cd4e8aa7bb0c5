# expect: line=5 key=domain.units message="must be one of mm, cm" message="'furlong'"
# drawing input: an unknown unit
domain:
  file: part.dxf
  units: furlong
size: 2
