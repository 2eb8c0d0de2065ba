"""Planar contacts in numbers: points, inward normals, tangents, per-contact friction, and the primitive
wrenches of their friction cones (docs/theory.md §1: ``ω = (d, λ·cross(p − G, d))``, cone edges ``d = n ± μ t``;
one wrench ``n`` at μ = 0).

A contact's ``friction`` is its own coefficient, or None when it takes the problem's μ (the one
``friction-requirement`` looks for).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def cross2(a, b):
    """The 2-D cross product over the last axis."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True, eq=False)
class Contacts:
    """``k`` contacts of a grasp about the centre of mass ``center``."""

    points: np.ndarray  # k×2
    normals: np.ndarray  # k×2 inward unit normals
    tangents: np.ndarray  # k×2 unit edge directions
    friction: tuple[float | None, ...]
    center: np.ndarray
    edges: tuple[int, ...] = ()
    at: tuple[float, ...] = ()

    @property
    def k(self) -> int:
        return len(self.points)

    @property
    def arms(self) -> np.ndarray:
        return self.points - self.center

    def mu_of(self, mu: float) -> np.ndarray:
        """Every contact's coefficient when the free ones take ``mu``."""
        return np.array([mu if f is None else f for f in self.friction], dtype=float)

    def primitive(self, mu: float, lam: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``(W, owner)``: the primitive wrenches (m×3) at friction ``mu`` and the contact of each."""
        W, owner = [], []
        for c, m in enumerate(self.mu_of(mu)):
            n, t, r = self.normals[c], self.tangents[c], self.arms[c]
            for d in ([n + m * t, n - m * t] if m > 0 else [n]):
                W.append([d[0], d[1], lam * cross2(r, d)])
                owner.append(c)
        return np.array(W, dtype=float), np.array(owner, dtype=int)

    def limit_generators(self, lam: float = 1.0) -> np.ndarray:
        """The wrenches of ``n``, ``t`` and ``−t`` for every contact taking the free μ (``n`` alone for a
        fixed one at its own μ, as its cone edges): their positive span is the union over all finite μ."""
        rows = []
        for c, f in enumerate(self.friction):
            n, t, r = self.normals[c], self.tangents[c], self.arms[c]
            dirs = [n, t, -t] if f is None else ([n + f * t, n - f * t] if f > 0 else [n])
            rows += [[d[0], d[1], lam * cross2(r, d)] for d in dirs]
        return np.array(rows, dtype=float)

    def cone_edges(self, mu: float) -> np.ndarray:
        """k×2×2: each contact's two unit cone edges at ``mu`` (equal for a frictionless contact)."""
        m = self.mu_of(mu)[:, None]
        e = np.stack([self.normals + m * self.tangents, self.normals - m * self.tangents], axis=1)
        return e / np.linalg.norm(e, axis=-1, keepdims=True)

    def scale(self) -> float:
        """A length of the grasp (largest arm, at least the contacts' spread), for λ and tolerances."""
        spread = float(np.ptp(self.points, axis=0).max()) if self.k > 1 else 0.0
        return max(float(np.linalg.norm(self.arms, axis=1).max()), spread, 1e-300)


def from_fingers(poly, center, fingers, ats=None) -> Contacts:
    """The contacts of ``fingers`` (spec entries with ``edge``, ``at``, ``friction``) on ``poly``;
    ``ats`` overrides the fractions (a search's placement)."""
    ats = [f.at for f in fingers] if ats is None else list(ats)
    return on_edges(poly, center, [f.edge for f in fingers], ats, [f.friction for f in fingers])


def on_edges(poly, center, edges, ats, friction=None) -> Contacts:
    """Contacts on ``edges`` at fractions ``ats`` (friction None: the free μ)."""
    friction = tuple(friction) if friction is not None else (None,) * len(edges)
    pts = np.array([poly.point(e, a) for e, a in zip(edges, ats)], dtype=float)
    nrm = np.array([poly.inward_normal(e) for e in edges], dtype=float)
    tan = np.array([poly.edge_direction(e) for e in edges], dtype=float)
    return Contacts(pts, nrm, tan, tuple(None if f is None else float(f) for f in friction),
                    np.asarray(center, float), tuple(int(e) for e in edges), tuple(float(a) for a in ats))
