"""Three-finger prehension (docs/theory.md §2): fixed contacts, or the whole-polygon search with certified bounds.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`) is imported only when a
problem of this family is solved or compiled.

Public surface (what :mod:`optigrip.references` uses), loaded on first access: the prehension frame and
an edge's feature in it (``frame_for``, ``edge_feature``), docs/theory.md §2's analytic optimum of three edges
(``edge_triple``) and its closed form alone (``edge_closed_form``).
"""
from __future__ import annotations

#: Public name -> the sub-module defining it (imported on first access, so the package stays light).
_EXPORTS = {"edge_feature": "geometry", "frame_for": "geometry", "edge_triple": "analytic",
            "edge_closed_form": "analytic"}
__all__ = ["edge_closed_form", "edge_feature", "edge_triple", "frame_for"]


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
