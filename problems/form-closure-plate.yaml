# General form closure (paper 000's open problem, SPEC §6): a 4 x 2 plate, four frictionless fingers
# (5 % of each edge kept free at the corners), against a unit push in any direction at the two points
# where a tool will touch the part; the whole search over edge assignments, every candidate decided by
# the bisection certificate.
name: form-closure-plate
problem: form-closure
objective: total
margin: 0.1
load_points: [[1.5, 0.5], [-1.0, -0.8]]
object:
  vertices: [[-2, -1], [2, -1], [2, 1], [-2, 1]]
# 3.390437 (both load points equal at the optimum); the LP over 3600 force directions at the grip,
# written apart from the solver (tests/form_closure), gives 3.3904370 at both points.
expect: {value: 3.390437, tolerance: 1.0e-5}
