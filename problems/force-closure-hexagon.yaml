# Best four-finger frictionless grip (Ferrari-Canny L1 epsilon) of a convex hexagon: every 4-multiset of
# edges with at least three distinct edges is searched; the best grip is certified by bisection.
name: force-closure-hexagon
problem: force-closure
object:
  vertices: [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
torque_weight: 1.0
