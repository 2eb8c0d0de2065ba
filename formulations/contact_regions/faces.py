"""Four primitive wrenches on fixed edges in numbers: the tetrahedron's face normals ``n_m`` and signed
determinants ``D_m`` as affine maps of the contacts' fractions (numpy, independent of the CasADi NLP).

Four frictionless contacts give one wrench each; two frictional contacts give two each (``n ± μt``),
sharing their contact's fraction.  Every torque is affine in its contact's fraction and every ``n_m``
and ``D_m`` is affine in the torques (docs/theory.md §3), so evaluating at ``a = 0`` and at the unit fractions
gives the maps exactly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.friction.geometry import Grip


@dataclass(frozen=True)
class AffineFaces:
    """``n_m(a) = N0[m] + N1[m] @ a`` (3-vectors) and ``D_m(a) = D0[m] + D1[m] @ a`` for fractions ``a`` (k)."""

    N0: np.ndarray  # (4, 3)
    N1: np.ndarray  # (4, 3, k)
    D0: np.ndarray  # (4,)
    D1: np.ndarray  # (4, k)

    def normals(self, a) -> np.ndarray:
        return self.N0 + self.N1 @ np.asarray(a, float)

    def dets(self, a) -> np.ndarray:
        return self.D0 + self.D1 @ np.asarray(a, float)


def tetra(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face normals (4×3) and ``(−1)^m det(others)`` (4,) of four wrenches (rows)."""
    normals, dets = np.empty((4, 3)), np.empty(4)
    for m in range(4):
        a, b, c = w[[j for j in range(4) if j != m]]
        normals[m] = np.cross(b - a, c - a)
        dets[m] = (-1) ** m * np.linalg.det(np.array([a, b, c]))
    return normals, dets


def affine_faces(grip: Grip) -> AffineFaces:
    """The affine face maps of a grip with exactly four primitive wrenches."""
    if grip.m != 4:
        raise ValueError(f"the face maps need exactly 4 primitive wrenches, this grip has {grip.m}")
    k = grip.k
    N0, D0 = tetra(grip.wrenches(np.zeros(k)))
    N1, D1 = np.empty((4, 3, k)), np.empty((4, k))
    for c in range(k):
        Nc, Dc = tetra(grip.wrenches(np.eye(k)[c]))
        N1[:, :, c], D1[:, c] = Nc - N0, Dc - D0
    return AffineFaces(N0, N1, D0, D1)
