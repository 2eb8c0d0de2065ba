# Fourth-finger placement on a polygon: three fingers fixed on edges 0, 2 and 4 of a hexagon, the
# fourth free on edge 3; cross-checked by paper 001's Proposition 3 and by qhull.  Here the face of the
# three fixed wrenches (which Proposition 3's Q(tau4) leaves out) is the binding one: eps = D_123 = 0.0933.
# torque_weight: 1 (the papers' choice) is kept explicitly because docs/theory.md §3.1 quotes this example with it;
# with the default `auto` (lambda = 1/rho = 0.395282) eps = D_123 = 0.0469954.
# Expectation from an independent route: G by shapely, the finger lines by plain numpy, Proposition 3
# (Case 1, D_123 = 0.09333919) and qhull sampled at 20001 points of edge 3 (max 0.09333919).
name: fourth-finger-hexagon
problem: fourth-finger
object:
  vertices: [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
torque_weight: 1
fingers:
  - {edge: 0, at: 0.3}
  - {edge: 2, at: 0.5}
  - {edge: 4, at: 0.6}
  - {edge: 3}
expect: {value: 0.0933392, tolerance: 1.0e-6}
