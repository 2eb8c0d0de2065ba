"""Four-finger form semiclosure (docs/theory.md §3.2): fixed edges, or the whole-polygon search with certified bounds.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`) is imported only when a
problem of this family is solved or compiled.
"""
