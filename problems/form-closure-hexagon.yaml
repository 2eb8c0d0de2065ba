# General form closure (paper 000's open problem, SPEC §6): a unit push anywhere on a regular hexagon, in
# any direction; the worst point is a vertex of the hull. Four frictionless fingers, the whole search.
name: form-closure-hexagon
problem: form-closure
margin: 0.05
objective: total
object:
  vertices: [[1, 0], [0.5, 0.8660254037844386], [-0.5, 0.8660254037844386], [-1, 0], [-0.5, -0.8660254037844386], [0.5, -0.8660254037844386]]
