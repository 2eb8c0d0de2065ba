"""Grasps with friction (issue 12): parallel jaws (2 contacts), three-finger hands (3), and 4 for completeness.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`: branch and bound, NLPs,
qhull, certificates) is imported only when a friction grasp is solved or compiled.
"""
