# Fourth-finger placement on a polygon: three fingers fixed on edges 0, 2 and 4 of a hexagon, the
# fourth free on edge 3; cross-checked by paper 001's Proposition 3 and by qhull.  Here the face of the
# three fixed wrenches (which Proposition 3's Q(tau4) leaves out) is the binding one: eps = D_123 = 0.0933.
name: fourth-finger-hexagon
problem: fourth-finger
object:
  vertices: [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
fingers:
  - {edge: 0, at: 0.3}
  - {edge: 2, at: 0.5}
  - {edge: 4, at: 0.6}
  - {edge: 3}
