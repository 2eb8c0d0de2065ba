"""Four-finger force closure and fourth-finger placement (SPEC §3.1): Ferrari–Canny ε, Proposition 3, and the
whole-polygon search with certified bounds.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`) is imported only when a
problem of this family is solved or compiled.
"""
from __future__ import annotations


def __getattr__(name: str):
    if name in ("solve", "nlps", "instances"):
        from optigrip.formulations.force_closure import solver

        return getattr(solver, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
