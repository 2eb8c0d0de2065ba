# Parallel-jaw grasp of a 120 mm L-bracket with friction, the jaw opening limited to 60 mm.
# Without the limit the best grip spans the whole bracket (edges 1 and 5, ε = 0.2610); with it the
# jaws close across the 20 mm leg.  Expected value: the bisection certificate (SOCP, docs/theory.md §3) run on
# every edge pair gives max ε ∈ [0.05979704052, 0.05979704104] (edges 0 and 2).
name: friction-l-bracket-jaw
problem: friction-grasp
object:
  vertices: [[0, 0], [120, 0], [120, 20], [20, 20], [20, 80], [0, 80]]
contacts: 2
friction: 0.5
quality: l1
torque_weight: auto
max_width: 60
expect: {value: 0.0597970405, tolerance: 1.0e-6}
