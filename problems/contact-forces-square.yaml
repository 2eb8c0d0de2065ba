# Optimal contact forces on a 2 × 2 square held by a parallel jaw (fingers at the middles of the side
# edges, μ = 0.5) and a third finger on top, against its weight (1 N down at G); and the grasp's
# resistance polar at a normal-force limit of 1 N.  Only friction can carry the weight: each side finger
# carries 0.5 N tangentially, so it presses 0.5/μ = 1 N and sits on its cone's edge; the top finger
# would only add load and stays idle.  Total normal force 2 N, certified by the LP dual u = (0, 2, 0)
# (every cone edge has ω·u ≤ 1, and −w·u = 2).
name: contact-forces-square
problem: contact-forces
object:
  vertices: [[0, 0], [2, 0], [2, 2], [0, 2]]
friction: 0.5
fingers:
  - {edge: 1, at: 0.5}
  - {edge: 3, at: 0.5}
  - {edge: 2, at: 0.5}
load: {force: [0, -1], at: [1, 1]}
objective: total
polar: {directions: 36, force_limit: 1.0}
expect: {value: 2.0, tolerance: 1.0e-6}
