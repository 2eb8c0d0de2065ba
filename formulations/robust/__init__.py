"""Placement error (docs/theory.md §5): worst-case quality over a box of finger positions by the corner theorem.

:mod:`.model` is what a family declares (light: no numpy work, no solver imports); :mod:`.corners`
evaluates the two co-rotational corners; :mod:`.attach` is the pipeline's post-solve step that gives every
result of a declaring family its ``robustness`` record.
"""
