# Obtuse triangle whose centre of mass projects outside one side (paper 000 Figure 13).
# Closed form 1/sin(alpha_min/2), alpha_min = atan2(0.6, 3.5) at vertex 1: 11.7942303769.
name: semiclosure-obtuse
problem: semiclosure
objective: total
object:
  vertices: [[0, 0], [4, 0], [0.5, 0.6]]
expect: {value: 11.794230376943583, tolerance: 1.0e-4}
