"""Per-edge arrays of a polygon, as the whole-polygon searches and their bounds read them (one row per edge,
vectorised over many candidates at once).

Force closure builds them from the polygon (:meth:`EdgeArrays.from_polygon`: every edge, NaN fractions
where the margin leaves no room, torques about the part's centre); prehension from its edge features in
its own frame (:meth:`EdgeArrays.of`: the edges with room only).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class EdgeArrays:
    """Edges as arrays: start ``a`` (m, 2), vector ``e`` (m, 2), unit inward normal ``n`` (m, 2), admissible
    fractions ``[lo, hi]`` (m,) (NaN: no room for a finger), and the torque ``tau0 + at * tau1`` of a unit
    normal force at fraction ``at`` about the frame's origin, weighted by ``torque_weight`` in a wrench.

    ``tau0`` / ``tau1`` default to ``cross(a, n)`` / ``cross(e, n)``.
    """

    a: np.ndarray
    e: np.ndarray
    n: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    torque_weight: float = 1.0
    tau0: np.ndarray | None = None
    tau1: np.ndarray | None = None

    def __post_init__(self):
        if self.tau0 is None:
            object.__setattr__(self, "tau0", _cross(self.a, self.n))
        if self.tau1 is None:
            object.__setattr__(self, "tau1", _cross(self.e, self.n))

    @classmethod
    def from_polygon(cls, poly, center, margin: float, torque_weight: float) -> EdgeArrays:
        """Every edge of ``poly``, in the part's frame shifted to ``center``, the fractions that keep
        ``margin`` (a length) free at both ends, torques as :meth:`Polygon.torque_line` gives them."""
        m = poly.n
        c = np.asarray(center, dtype=float)
        box = [poly.fraction_interval(i, margin) for i in range(m)]
        tl = np.array([poly.torque_line(i, center) for i in range(m)])
        return cls(a=np.array([poly.edge_start(i) - c for i in range(m)]),
                   e=np.array([poly.edge_vector(i) for i in range(m)]),
                   n=np.array([poly.inward_normal(i) for i in range(m)]),
                   lo=np.array([b[0] if b else np.nan for b in box]),
                   hi=np.array([b[1] if b else np.nan for b in box]),
                   torque_weight=float(torque_weight), tau0=tl[:, 0], tau1=tl[:, 1])

    @classmethod
    def of(cls, features) -> EdgeArrays:
        """Edge features (``a``, ``e``, ``n``, ``lo``, ``hi`` each; prehension's, in its frame), in order."""
        if not features:
            z = np.zeros((0, 2))
            return cls(z, z, z, np.zeros(0), np.zeros(0))
        return cls(np.array([f.a for f in features]), np.array([f.e for f in features]),
                   np.array([f.n for f in features]), np.array([f.lo for f in features]),
                   np.array([f.hi for f in features]))

    def __len__(self) -> int:
        return len(self.n)

    def take(self, rows: np.ndarray) -> EdgeArrays:
        """The same numbers for ``rows`` only, in that order (a search's rank order)."""
        return EdgeArrays(self.a[rows], self.e[rows], self.n[rows], self.lo[rows], self.hi[rows], self.torque_weight,
                          self.tau0[rows], self.tau1[rows])

    @property
    def usable(self) -> np.ndarray:
        """Edges with room for a finger (a fraction box)."""
        return np.isfinite(self.lo)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
