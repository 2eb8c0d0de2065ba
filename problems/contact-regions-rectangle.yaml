# Independent contact regions (docs/theory.md §5) for a parallel jaw with friction μ = 0.5 on the two long sides
# of a 4 × 1 plate: the longest equal intervals, one per jaw, such that EVERY pair of contact points
# (one from each interval) holds with ε ≥ t = half the sides' best ε.  The worst pair is a corner of the
# intervals where both jaws slid the same way round the outline (the corner theorem), i.e. the jaws
# misaligned by ℓ.  Expected value from an independent route: qhull ε of the four friction-cone wrenches,
# bisection on the misalignment d of two centred jaws until ε(d) = ε(0)/2: d = 0.25 = ℓ (as t → 0, ℓ → μ·h
# = 0.5, Nguyen's cone condition).
name: contact-regions-rectangle
problem: contact-regions
object:
  vertices: [[0, 0], [4, 0], [4, 1], [0, 1]]
contacts: 2
friction: 0.5
edges: [0, 2]
quality: {fraction: 0.5}
expect: {value: 0.25, tolerance: 1.0e-6}
