# An L-shaped plate, searched whole.  No three of its edges positively span (all normals
# are axis-parallel); its best grip uses the reflex vertex 3 with H on the far side of it (the
# Departure of docs/theory.md §2) and reaches the bound W/mu = 1 / 0.5 = 2, which certifies it as the global optimum.
name: prehension-l-plate
problem: prehension
object:
  vertices: [[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]
friction: 0.5
weight: 1.0
expect: {value: 2.0, tolerance: 1.0e-6}
