# The parallel-jaw placement on an irregular hexagon that needs the least friction, the jaw opening
# limited to 3.  Two contacts need μ* = tan max(θ1, θ2) (Nguyen), θ the angles between the segment and
# the inward normals, so over an edge pair the least μ* is the bisector of the two normals clamped to
# the reachable directions: exact per pair, the search's bound and value at once.
# Expected value: edges 1 and 4 are nearly parallel and a jaw along the bisector of n1 and −n4 fits in
# the opening, so μ* = tan(½·angle(n1, −n4)) = 0.004504413109279 (computed from the two edge vectors
# alone); dense sampling of every edge pair (2001² placements each) finds nothing below 0.0045047.
name: friction-requirement-hexagon-jaw
problem: friction-requirement
object:
  vertices: [[2.0, 0.0], [1.1, 1.6], [-0.9, 1.4], [-2.1, 0.1], [-1.0, -1.5], [1.2, -1.3]]
contacts: 2
friction: 0.5
max_width: 3.0
expect: {value: 0.004504413109279, tolerance: 1.0e-9}
