# A trapezoid with anti-parallel bases (paper 000, Figure 8): one finger on the top edge 2, two on the
# bottom edge 0.  G (area centroid) is at height 8/9, so a = 10/9 (from the top), b = 8/9 (from the
# bottom); G projects inside both edges, so the closed form holds:
# total force = 2 max(a, b) / (a + b) * W / mu = (10/9) * 2 = 20/9.
name: prehension-trapezoid
problem: prehension
object:
  vertices: [[0, 0], [4, 0], [3, 2], [1, 2]]
friction: 0.5
weight: 1.0
contacts: [{edge: 2}, {edge: 0}, {edge: 0}]
expect: {value: 2.2222222222, tolerance: 1.0e-6}
