"""Grasps with friction (issue 12): parallel jaws (2 contacts), three-finger hands (3), and 4 for completeness.

The package is light on purpose: the registry imports :mod:`.family` (the declarations) whenever it
lists the families, which imports this package; the solver (:mod:`.solver`: branch and bound, NLPs,
qhull, certificates) is imported only when a friction grasp is solved or compiled.

Public surface (what :mod:`optigrip.references` uses), loaded on first access: the branch and bound's
batched wrench boxes (``make_batch``), the batched exact ε (``epsilon_batch``), the torque weight λ
(``torque_weight``), and :func:`bound_order` (which bound the search proves with).
"""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

#: Public name -> the sub-module defining it (imported on first access, so the package stays light).
_EXPORTS = {"make_batch": "bnb", "epsilon_batch": "geometry", "torque_weight": "spec"}
__all__ = ["bound_order", "epsilon_batch", "make_batch", "torque_weight"]


@contextmanager
def bound_order(order: str) -> Iterator[None]:
    """Within the block, friction-grasp searches prove their answers with the ``"second"``-order bound
    (the default: :mod:`.second_order`) or the ``"first"``-order one alone (exact support over the box for
    directions fixed at its centre; gaps close as O(width))."""
    if order not in ("first", "second"):
        raise ValueError(f"order must be 'first' or 'second', got {order!r}")
    from optigrip.formulations.friction import solver

    saved, solver.BOUND = solver.BOUND, order
    try:
        yield
    finally:
        solver.BOUND = saved


def __getattr__(name: str):
    if name in _EXPORTS:
        import importlib

        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
