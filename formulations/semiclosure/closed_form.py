"""Paper 000 §3.3: the optimum L1 form semiclosure of a triangle is ``F = 1 / sin(alpha_min / 2)``.

``1 / sin(alpha_min / 2)`` is the distance from the incentre to the farthest vertex of the triangle
scaled to unit inradius — the ``w = 0`` polygon of the dual (9).  Computed here from the vertices alone.

When it holds (:func:`is_optimum`).  Every grip of a triangle uses the three inward normals (a
fourth finger repeats one), whose consecutive gaps are ``pi - alpha_j``, so the torque-free bound gives
``F >= F0 = sec((pi - alpha_min) / 2) = 1 / sin(alpha_min / 2)`` for every grip and every G (docs/theory.md §3:
dropping the torque row relaxes the inner LP).  The bound is attained when three fingers can push
through G, i.e. when G's orthogonal projection onto each side lies in that side's admissible part
(within ``margin`` of neither end): then the three forces balance every force through G with zero
torque and cost exactly ``F0`` (the flat grip of docs/theory.md §3).  That is the hypothesis checked here; it
holds for every acute triangle with G inside, and fails e.g. for G = (5, 5) outside the triangle
(0, 0), (2, 0), (1, 1.7), where the optimum is 15.19786 and the formula's 2.01419 is only the bound.
Outside the hypothesis the formula is reported as a lower bound, never as the optimum.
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
    """``1 / sin(alpha_min / 2)``: a lower bound of every grip's worst-case total force, the optimum
    where :func:`is_optimum` holds."""
    return float(1.0 / np.sin(triangle_angles(vertices).min() / 2))


def is_optimum(vertices, center, margin: float = 0.0) -> bool:
    """True when G projects onto the admissible part of every side (the hypothesis above)."""
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(center, dtype=float)
    for j in range(3):
        e = v[(j + 1) % 3] - v[j]
        length2 = float(e @ e)
        at = float((c - v[j]) @ e) / length2
        room = margin / np.sqrt(length2)
        if not room <= at <= 1.0 - room:
            return False
    return True
