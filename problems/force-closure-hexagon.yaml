# Best four-finger frictionless grip (Ferrari-Canny L1 epsilon) of a convex hexagon: every 4-multiset of
# edges with at least three distinct edges is searched; the best grip is certified by bisection.
# torque_weight is the default `auto`: lambda = 1/rho, rho = 2.529842 (G = area centroid to the farthest
# vertex), so epsilon does not depend on the unit of length.
# Expectation from an independent route: G by shapely, the finger lines by plain numpy, and the bisection
# certificate (conic feasibility, Clarabel; no NLP) run on every one of the 4-multisets: the best is
# edges (1, 2, 4, 5) with 0.3417620 <= max eps <= 0.3417620 (bracket width 4e-11), witness checked by qhull.
name: force-closure-hexagon
problem: force-closure
object:
  vertices: [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
expect: {value: 0.3417620, tolerance: 1.0e-6}
