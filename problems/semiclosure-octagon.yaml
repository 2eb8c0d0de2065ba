# A regular octagon, searched whole (every 4-multiset of edges).  Four fingers at the midpoints of
# every other edge push through G (normals 90° apart): a flat grip whose dual w = 0 polygon is a square
# circumscribing the unit circle, so the worst-case total force is its farthest vertex, sqrt(2).  No grip
# does better: any four unit normals leave a gap of at least 90° between neighbours, and the w = 0 polygon
# then has a vertex at distance >= 1 / cos(45°) = sqrt(2) (paper 000 §3.3: F(c) >= F0).
name: semiclosure-octagon
problem: semiclosure
objective: total
object:
  vertices: [[0.995004165278, 0.099833416647], [0.632981306677, 0.774167078477], [-0.099833416647, 0.995004165278], [-0.774167078477, 0.632981306677], [-0.995004165278, -0.099833416647], [-0.632981306677, -0.774167078477], [0.099833416647, -0.995004165278], [0.774167078477, -0.632981306677]]
expect: {value: 1.4142135624, tolerance: 1.0e-6}
