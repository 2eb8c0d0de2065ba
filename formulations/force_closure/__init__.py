"""Four-finger force closure and fourth-finger placement (docs/theory.md §3.1): Ferrari–Canny ε, Proposition 3, and the
whole-polygon search with certified bounds.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`) is imported only when a
problem of this family is solved or compiled.

Public surface (what :mod:`optigrip.references` uses), loaded on first access: Proposition 3's case
enumeration (``enumerate_case``), the vectorised exact ε of placements on
:class:`~optigrip.formulations.edges.EdgeArrays` (``epsilon``) and the torque weight λ of a problem
(``torque_weight``).
"""
from __future__ import annotations

#: Public name -> the sub-module defining it (imported on first access, so the package stays light).
_EXPORTS = {"enumerate_case": "proposition3", "epsilon": "bounds", "torque_weight": "grip"}
__all__ = ["enumerate_case", "epsilon", "torque_weight"]


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
