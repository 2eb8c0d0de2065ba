# Paper 000 §3.3: the optimum L1 semiclosure of a triangle is 1/sin(alpha_min/2); equilateral: 2.
name: semiclosure-equilateral
problem: semiclosure
objective: total
object:
  vertices: [[0, 0], [2, 0], [1, 1.7320508075688772]]
expect: {value: 2.0, tolerance: 1.0e-5}
