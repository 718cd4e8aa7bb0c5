# expect: line=5 key=sizes message="'sizes' belongs to outline input"
divisions: 2
points: {1: [0, 0], 2: [1, 0], 3: [0, 1]}
fans: [{n1: [1], n2: [2], n3: [3]}]
sizes: [{near: [0, 0], size: 0.1}]
