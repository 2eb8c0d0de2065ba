"""Symbolic faces of the wrench tetrahedron of four unit wrenches (docs/theory.md §3), shared by the force-closure
and semiclosure formulations.

For wrenches ``w[0..3]`` the face opposite ``w[m]`` has vertices ``a, b, c`` (the others, in order),
normal ``n_m = (b - a) x (c - a)`` and ``n_m . a = det(a, b, c)``.  The grip is in closure when
``s * (-1)^m det(others)`` is strictly positive for all ``m`` for one orientation ``s = +-1``.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class Face:
    """Face opposite wrench ``m``: its normal and its signed determinant ``(-1)^m det(others)``."""

    m: int
    normal: ca.SX
    signed_det: ca.SX


def det3(a, b, c):
    """det of the 3x3 matrix with columns a, b, c (symbolic)."""
    return ca.dot(a, ca.cross(b, c))


def faces(w) -> tuple[Face, ...]:
    """The four faces of the tetrahedron of wrenches ``w`` (a sequence of four 3-vectors)."""
    out = []
    for m in range(4):
        a, b, c = (w[k] for k in range(4) if k != m)
        out.append(Face(m, ca.cross(b - a, c - a), (-1) ** m * det3(a, b, c)))
    return tuple(out)


def wrench(direction, tau, torque_weight):
    """Symbolic unit wrench ``(d_x, d_y, lambda * tau)``."""
    return ca.vertcat(direction[0], direction[1], torque_weight * tau)
