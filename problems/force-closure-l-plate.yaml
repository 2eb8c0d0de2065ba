# Best four-finger frictionless grip of the L-shaped plate of SPEC §4 (a concave polygon: edges only).
name: force-closure-l-plate
problem: force-closure
object:
  vertices: [[0, 0], [4, 0], [4, 1.2], [1.5, 1.2], [1.5, 3], [0, 3]]
  center_of_mass: [1.4, 1.1]
margin: 0.05
