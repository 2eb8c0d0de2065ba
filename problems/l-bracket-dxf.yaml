# A 120 mm L-bracket read from a DXF drawing: one closed LWPOLYLINE with a filleted inner corner (a bulge)
# and a CIRCLE hole, on layer OUTLINE (a TEXT on layer NOTES is ignored). Regenerate the drawing with
# `python problems/make_l_bracket.py`.
# expect: from an independent route (`python problems/make_l_bracket.py --reference`): the part given as plain
# vertices, the fillet cut into 4 chords by the sagitta rule for the chordal tolerance 0.12 mm (the default,
# 1e-3 x part size), the centre of mass in closed form with the true circular hole, (43.7566, 22.9522) mm,
# every finger on an edge (each edge multiset solved as fixed contacts), gives 2.62955. The tolerance 2e-3
# covers the flattened hole moving G by about 0.02 mm.
# The fillet's chord vertices are smooth points (no vertex contact there, issue 20 §2); finger 2 sits on a
# chord, whose normal differs from the true fillet's by up to 11.25° (the result's outline block says so).
name: l-bracket-dxf
problem: prehension
object:
  file: l-bracket.dxf
  units: mm
friction: 0.5
weight: 1.0
expect: {value: 2.62955, tolerance: 2.0e-3}
