# expect: line=5 key=auto_sizes message="belongs to outline input"
divisions: 4
points: {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]}
fans: [{center: 5, loop: [1, 2, 3, 4]}]
auto_sizes: true
