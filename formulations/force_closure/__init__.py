"""Four-finger force closure and fourth-finger placement (SPEC §3.1): Ferrari–Canny ε, Proposition 3, and the
whole-polygon search with certified bounds.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`) is imported only when a
problem of this family is solved or compiled.
"""
