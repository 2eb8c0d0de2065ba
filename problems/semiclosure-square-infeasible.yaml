# Edges 0, 1, 2 of a square push up, left and down: nothing pushes right, so no semiclosure grip.
name: semiclosure-square-infeasible
problem: semiclosure
object:
  vertices: [[0, 0], [1, 0], [1, 1], [0, 1]]
edges: [0, 1, 2, 2]
expect: {status: infeasible}
