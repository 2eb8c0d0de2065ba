"""General form closure (paper 000's open problem; docs/theory.md §9): four frictionless fingers against a unit force
applied anywhere on the part (or at given load points), in any direction.

Light on purpose, as every family package: the registry imports :mod:`.family`; the solver
(:mod:`.solver`) is imported only when a problem of this family is solved or compiled.
"""
