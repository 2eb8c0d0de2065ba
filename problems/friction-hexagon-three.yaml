# Three-finger grasp of a regular hexagon (circumradius 50 mm) with friction μ = 0.5.
# Expected value: qhull (scipy, independent of the solver) at the symmetric grip found by hand — one
# finger at the middle of edge 0, two at the ends of the opposite edge 3 — gives ε = 0.458769239; the
# test checks that dense random sampling of every edge triple stays below it.
name: friction-hexagon-three
problem: friction-grasp
object:
  vertices: [[50, 0], [25, 43.30127018922193], [-25, 43.30127018922193], [-50, 0], [-25, -43.30127018922193],
             [25, -43.30127018922193]]
contacts: 3
friction: 0.5
quality: l1
expect: {value: 0.458769239, tolerance: 1.0e-6}
