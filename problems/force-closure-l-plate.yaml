# Best four-finger frictionless grip of the L-shaped plate of docs/theory.md §4 (a concave polygon: edges only).
# torque_weight is the default `auto`: lambda = 1/rho, rho = 2.823119 (G to vertex (4, 0)).
# Expectation from an independent route: the bisection certificate (conic feasibility, no NLP) on every
# 4-multiset of edges, finger lines by plain numpy with the 0.05 margin: max eps = 0.3433927 (bracket
# width 5e-11; edges (0, 1, 4, 5) and (0, 2, 3, 5) tie to 1e-8), witness checked by qhull.
name: force-closure-l-plate
problem: force-closure
object:
  vertices: [[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]
  center_of_mass: [1.4, 1.1]
margin: 0.05
expect: {value: 0.3433927, tolerance: 1.0e-6}
