"""The epigraph lift shared by every formulation.

A max-min objective ``max_x min_m num_m(x) / den_m(x)`` (``den_m > 0`` where it matters) becomes
``max t`` subject to ``t * den_m - num_m <= 0``; a min-max ``min_x max_m num_m / den_m`` becomes
``min t`` subject to ``num_m - t * den_m <= 0``.  Ratios are given with their denominators cleared so
that nothing divides by zero.  The epigraph variable ``t`` is appended as the last entry of ``x``.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Ratio:
    """One piece ``num / den`` of a max-min (or min-max) objective."""

    num: ca.SX
    den: ca.SX


@dataclass(frozen=True, eq=False)
class SymbolicNLP:
    """A symbolic NLP: ``min f(x, p)`` s.t. ``lbg <= g(x, p) <= ubg``; bounds on x come per instance.

    ``key`` names the problem *structure*: two NLPs with the same key are interchangeable, so the
    backend compiles one solver per key and solves every instance of that structure by changing ``p``.
    """

    key: str
    x: ca.SX
    p: ca.SX
    f: ca.SX
    g: ca.SX
    lbg: np.ndarray
    ubg: np.ndarray
    x_names: tuple[str, ...]
    p_names: tuple[str, ...]
    g_names: tuple[str, ...] = field(default=())

    @property
    def nx(self) -> int:
        return int(self.x.numel())

    @property
    def np(self) -> int:
        return int(self.p.numel())

    @property
    def ng(self) -> int:
        return int(self.g.numel())

    def as_dict(self) -> dict:
        return {"x": self.x, "p": self.p, "f": self.f, "g": self.g}


def lift(key: str, x: ca.SX, p: ca.SX, pieces: Sequence[Ratio], *,
         sense: Literal["max", "min"], x_names: Sequence[str], p_names: Sequence[str],
         extra_g: Sequence[ca.SX] = (), extra_lbg: Sequence[float] = (), extra_ubg: Sequence[float] = (),
         extra_names: Sequence[str] = (), t_name: str = "t") -> SymbolicNLP:
    """Lift ``sense``-of-ratios over ``x`` into an epigraph NLP with variables ``[x; t]``.

    Parameters
    ----------
    pieces:
        The ratios; ``sense="max"`` maximises their minimum, ``sense="min"`` minimises their maximum.
    extra_g, extra_lbg, extra_ubg:
        Further constraints of the formulation (kept after the epigraph rows).
    """
    t = ca.SX.sym(t_name)
    rows = [(t * r.den - r.num) if sense == "max" else (r.num - t * r.den) for r in pieces]
    g = ca.vertcat(*rows, *extra_g)
    lbg = np.concatenate([np.full(len(rows), -np.inf), np.asarray(extra_lbg, dtype=float)])
    ubg = np.concatenate([np.zeros(len(rows)), np.asarray(extra_ubg, dtype=float)])
    f = -t if sense == "max" else t
    names = tuple(f"epigraph[{i}]" for i in range(len(rows))) + tuple(extra_names)
    return SymbolicNLP(key=key, x=ca.vertcat(x, t), p=p, f=f, g=g, lbg=lbg, ubg=ubg,
                       x_names=tuple(x_names) + (t_name,), p_names=tuple(p_names), g_names=names)
