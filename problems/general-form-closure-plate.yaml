# General form closure (paper 000's open problem, docs/theory.md §9): a 4 x 2 plate, four frictionless fingers
# (5 % of each edge kept free at the corners), against a unit push in any direction anywhere on the part
# (the worst point is a corner); the whole search over edge assignments, every candidate decided by
# the bisection certificate.
name: general-form-closure-plate
problem: form-closure
objective: total
margin: 0.1
object:
  vertices: [[-2, -1], [2, -1], [2, 1], [-2, 1]]
# 4.246939; the LP over 3600 force directions at the four corners, written apart from the solver
# (tests/form_closure), gives 4.2469386 at the grip.
expect: {value: 4.246939, tolerance: 1.0e-5}
