# A 120 mm L-bracket read from a DXF drawing: one closed LWPOLYLINE with a filleted inner corner (a bulge)
# and a CIRCLE hole, on layer OUTLINE (a TEXT on layer NOTES is ignored). Regenerate the drawing with
# `python problems/make_l_bracket.py`.
# expect: from an independent route (`python problems/make_l_bracket.py --reference`): the part given as plain
# vertices, the fillet cut into 4 chords by the sagitta rule for the chordal tolerance 0.12 mm (the default,
# 1e-3 x part size), the centre of mass in closed form with the true circular hole, (43.7566, 22.9522) mm,
# gives 2.57908. The tolerance 2e-3 covers the flattened hole moving G by about 0.02 mm.
# The optimum holds a reflex chord vertex of the fillet, so the value depends on the flattening tolerance
# (18 chords give 2.6214): state object.tolerance when it matters.
name: l-bracket-dxf
problem: prehension
object:
  file: l-bracket.dxf
  units: mm
friction: 0.5
weight: 1.0
expect: {value: 2.57908, tolerance: 2.0e-3}
