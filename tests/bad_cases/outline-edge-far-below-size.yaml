# expect: line=9 key=domain.outer[4] message='coarse triangulation' message='a feature far below the size' message='(7.5e-08, 1)'
# outline input: an edge of 1e-7 on a unit square (below 1e-6 of the extent)
domain:
  outer:
    - [0, 0]
    - [1, 0]
    - [1, 1]
    - [1.0e-07, 1]
    - [0, 1]
size: 0.05
