# expect: line=4 key=auto_sizes message="true or false"
domain: {outer: [[0, 0], [1, 0], [1, 1], [0, 1]]}
size: 0.1
auto_sizes: yes please
