"""Independent contact regions (docs/theory.md §5; Nguyen 1988, Ponce et al. 1997, Roa & Suárez 2009): one interval
per finger such that every choice of one point per interval has quality ε ≥ t, certified.

Light on purpose (the registry imports :mod:`.family`); :mod:`.solver` loads CasADi and Clarabel on use.
"""
