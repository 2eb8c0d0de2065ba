# Paper 000, Example 1: an isosceles triangle (base 2, height 2.5, half apex angle a = atan(1/2.5)),
# G at the centroid (g = 2.5/3).  Optimum: one finger at the middle of the base, two on the sides at
# height (1 + sin a) g = 1.14280; total force W/mu = 2 / 0.5 = 4 (the bound, attained).
name: prehension-triangle
problem: prehension
object:
  vertices: [[-1, 0], [1, 0], [0, 2.5]]
friction: 0.5
weight: 2.0
expect: {value: 4.0, tolerance: 1.0e-6}
