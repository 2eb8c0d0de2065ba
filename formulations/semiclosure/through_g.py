"""Flat grips: three or four fingers pushing through G, the degenerate optima the NLP cannot reach.

When three (or all four) of the edges let a finger sit at G's projection (torque 0) and their normals
positively span the plane, those fingers balance every force through G on their own, so the grip is a
form semiclosure whatever the remaining finger does (paper 000 §3.4's criterion: a positive solution
of (6) with alpha = beta = 0).  Its wrench tetrahedron is flat (``n_xy = 0`` and ``D = 0`` on the face
of the zero-torque fingers), so the ratio formulas of docs/theory.md §3 read 0/0 there and the NLP, whose rows
need every face in strict closure, can only approach it, slowly and often not at all.  Yet it is
often the optimum: with all four through G the value is the ``w = 0`` bound ``F0`` that no grip on
those edges can beat (paper 000 §3.3: ``F(c) >= F0``), e.g. on every regular polygon.

The value has a closed form.  The inner LP's dual is ``max u.p`` over a polygon ``K``:
``K = {p : d_k . p <= 1}`` for the total force and ``K = {p : sum_k max(0, d_k . p) <= 1}`` for the
largest force; the worst unit force then gives ``F = max_{p in K} ||p||``, found at a vertex of ``K``.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np

from optigrip.models.closure import directions_can_close


def _lines(directions, objective: str) -> list[tuple[np.ndarray, float]]:
    """Lines ``a . p = b`` on which the vertices of ``K`` lie."""
    d = [np.asarray(x, dtype=float) for x in directions]
    if objective == "total":
        return [(x, 1.0) for x in d]
    subsets = [s for r in range(1, len(d) + 1) for s in combinations(range(len(d)), r)]
    return [(sum(d[k] for k in s), 1.0) for s in subsets] + [(x, 0.0) for x in d]


def _inside(p, directions, objective: str, tol: float = 1e-9) -> bool:
    dots = np.array([np.dot(d, p) for d in directions])
    if objective == "total":
        return bool(np.all(dots <= 1 + tol))
    return bool(np.sum(np.maximum(dots, 0.0)) <= 1 + tol)


def value(directions, objective: str) -> float:
    """Worst-case total (``total``) or largest (``max``) force of zero-torque fingers (inf when their
    directions do not positively span the plane)."""
    if not directions_can_close(directions):
        return float("inf")
    best = 0.0
    for (a1, b1), (a2, b2) in combinations(_lines(directions, objective), 2):
        M = np.array([a1, a2])
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        p = np.linalg.solve(M, [b1, b2])
        if _inside(p, directions, objective):
            best = max(best, float(np.linalg.norm(p)))
    return best


def candidates(directions, tau_lo, tau_hi, objective: str):
    """``(value, fingers)`` for every set of 3 or 4 fingers that can all push through G, best first."""
    out = []
    for fingers in [c for r in (3, 4) for c in combinations(range(4), r)]:
        if all(tau_lo[k] <= 0.0 <= tau_hi[k] for k in fingers):
            v = value([directions[k] for k in fingers], objective)
            if np.isfinite(v):
                out.append((v, fingers))
    return sorted(out)
