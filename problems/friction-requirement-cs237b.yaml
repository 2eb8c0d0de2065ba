# The least friction that closes a grasp of the unit square (Stanford CS237B's worked example): a
# frictional finger at the middle of the bottom edge pushing up, frictionless ones on the right edge at
# height h − 0.5 pushing left and on the top edge at x = c pushing down (h = 0.5, c = 0.2).  Closed form:
# a strictly positive internal force needs μ h (a − b) = c (a + b) with a > b > 0, so μ* = c/h = 0.4.
name: friction-requirement-cs237b
problem: friction-requirement
object:
  vertices: [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
  center_of_mass: [0, 0]
friction: 0.8
fingers:
  - {edge: 0, at: 0.5}
  - {edge: 1, at: 0.5, friction: 0}
  - {edge: 2, at: 0.3, friction: 0}
expect: {value: 0.4, tolerance: 1.0e-6}
