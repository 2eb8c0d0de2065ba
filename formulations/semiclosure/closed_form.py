"""Paper 000 §3.3: the optimum L1 form semiclosure of a triangle is ``F = 1 / sin(alpha_min / 2)``.

``1 / sin(alpha_min / 2)`` is the distance from the incentre to the farthest vertex of the triangle
scaled to unit inradius — the ``w = 0`` polygon of the dual (9).  Computed here from the vertices alone.
"""
from __future__ import annotations

import numpy as np


def triangle_angles(vertices) -> np.ndarray:
    """Interior angles of a triangle (either orientation), from the law of cosines."""
    v = np.asarray(vertices, dtype=float)
    out = []
    for j in range(3):
        a, b = v[(j - 1) % 3] - v[j], v[(j + 1) % 3] - v[j]
        out.append(np.arccos(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1.0, 1.0)))
    return np.array(out)


def triangle_total(vertices) -> float:
    """Optimum worst-case total force per unit disturbing force, ``1 / sin(alpha_min / 2)``."""
    return float(1.0 / np.sin(triangle_angles(vertices).min() / 2))
