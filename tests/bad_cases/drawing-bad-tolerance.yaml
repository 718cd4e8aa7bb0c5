# expect: line=5 key=domain.tolerance message="tolerance must be positive"
# drawing input: a tolerance that is not positive
domain:
  file: part.dxf
  tolerance: -1.0e-6
size: 2
