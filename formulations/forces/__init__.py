"""How much friction, how much force (issue 23; docs/theory.md §7): ``friction-requirement`` (the least μ that
closes a grasp, fixed or searched) and ``contact-forces`` (optimal contact forces for a load).

The package is light on purpose: the registry imports :mod:`.family` whenever it lists the families; the
solvers (:mod:`.solver`: LPs through HiGHS, CasADi NLPs, certificates) load only when a problem of these
kinds is solved or compiled.
"""
