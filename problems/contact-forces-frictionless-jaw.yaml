# Three loads on a frictionless parallel jaw (μ = 0 at both fingers, at the middles of a square's side
# edges), solved together.  A horizontal push of 0.5 N through G is held by one finger pressing 0.5 N,
# but the weight (1 N down at G) needs a vertical force, and frictionless jaws push only horizontally:
# no forces balance it.  The status is infeasible on the LP's Farkas direction u = (0, 1, *) (both
# fingers' wrenches (±1, 0, 0) have ω·u = 0, the weight asks −w·u = 1 > 0), never on Ipopt's word.
name: contact-forces-frictionless-jaw
problem: contact-forces
object:
  vertices: [[0, 0], [2, 0], [2, 2], [0, 2]]
friction: 0.0
fingers:
  - {edge: 1, at: 0.5}
  - {edge: 3, at: 0.5}
loads:
  - {force: [0.5, 0], at: [1, 1]}
  - {force: [0, -1], at: [1, 1]}
  - {wrench: [-0.5, 0, 0]}
expect: {status: infeasible}
