"""Smooth points of flattened curves (issue 20 §2): the vertices that flattening an arc, a circle, an
ellipse, a spline or a Bézier curve creates are not corners, and a chord's normal differs from the true
curve's by the flattening's angular error.

The readers record each flattened curve as a :class:`Curve` (its points, in drawing order, and each
chord's angular error: the largest angle between the chord's direction and the true curve's tangent over
the chord).  :func:`mark` finds them in the final exterior ring by their exact coordinates (the readers
pass points through unchanged), so the marks survive chaining, reversal and the closing repeat.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: A curve's end point is a smooth join (the curve is tangent to its neighbour there) when the boundary
#: turns there by no more than the end chords' angular errors, times this slack for round-off.
TANGENT_SLACK = 1.25
#: The finer flattening that stands for the true curve where no closed form gives the chord's error.
REFINE = 100.0


@dataclass(frozen=True, eq=False)
class Curve:
    """One flattened curve: its points (start to end; ``closed``: a whole circle or closed spline, whose
    last chord returns to the first point) and each chord's angular error in radians."""

    points: np.ndarray
    angles: np.ndarray
    closed: bool = False


def arc_angles(points: np.ndarray, radius: float) -> np.ndarray:
    """Chord errors of a circular arc of ``radius``: half the angle each chord subtends, asin(c / 2r)."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.arcsin(np.clip(chords / (2.0 * radius), 0.0, 1.0))


def sampled_angles(points: np.ndarray, dense: np.ndarray) -> np.ndarray:
    """Chord errors against a much finer flattening ``dense`` of the same curve (same direction): each
    fine segment is assigned to the chord whose span its midpoint projects into, and the fine segments'
    own error (half the largest turn between two of them) is added."""
    chords = np.diff(points, axis=0)
    out = np.zeros(len(chords))
    fine = np.diff(dense, axis=0)
    u = fine / (np.linalg.norm(fine, axis=1)[:, None] + 1e-300)
    own = 0.5 * float(np.arccos(np.clip((u[:-1] * u[1:]).sum(1), -1.0, 1.0)).max()) if len(u) > 1 else 0.0
    mids = 0.5 * (dense[:-1] + dense[1:])
    for k, c in enumerate(chords):
        L2 = float(c @ c)
        if L2 == 0.0:
            continue
        t = (mids - points[k]) @ c / L2
        near = (t >= 0.0) & (t <= 1.0)
        dist = np.abs(np.cross(np.broadcast_to(c, mids.shape), mids - points[k])) / np.sqrt(L2)
        near &= dist <= np.sqrt(L2)
        if not near.any():
            continue
        f = fine[near]
        cos = (f @ c) / (np.linalg.norm(f, axis=1) * np.sqrt(L2) + 1e-300)
        out[k] = float(np.arccos(np.clip(cos, -1.0, 1.0)).max()) + own
    return out


def _turn(ring: np.ndarray, j: int) -> float:
    n = len(ring)
    a, b = ring[j] - ring[j - 1], ring[(j + 1) % n] - ring[j]
    c = float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def mark(exterior: np.ndarray, curves: list[Curve], join_tol: float = 0.0) -> tuple[tuple[int, ...], dict[int, float]]:
    """The smooth vertices of ``exterior`` and the angular error of each edge that is a chord.

    Points inside a curve are found by their exact coordinates; a curve's end points within ``join_tol``
    (chaining keeps one of two ends that meet within it).

    Returns
    -------
    smooth : tuple of int
        Vertices inside a flattened curve, and curve end points where the boundary turns by no more than
        the end chords' errors (the curve is tangent to its neighbour: a fillet meeting its lines).
    chords : dict
        Edge index -> the angular error of that chord (radians).
    """
    where: dict[tuple[float, float], list[tuple[int, int]]] = {}
    for c, curve in enumerate(curves):
        for k, p in enumerate(curve.points):
            where.setdefault((float(p[0]), float(p[1])), []).append((c, k))
    ends = [(c, k, curve.points[k]) for c, curve in enumerate(curves) if not curve.closed
            for k in (0, len(curve.points) - 1)]

    def hits(p) -> list[tuple[int, int]]:
        found = list(where.get((float(p[0]), float(p[1])), ()))
        found += [(c, k) for c, k, q in ends if (c, k) not in found and np.linalg.norm(q - p) <= join_tol]
        return found

    n = len(exterior)
    at = [hits(p) for p in exterior]
    chords: dict[int, float] = {}
    for i in range(n):
        for c, k in at[i]:
            curve = curves[c]
            m = len(curve.points)
            for c2, k2 in at[(i + 1) % n]:
                if c2 != c:
                    continue
                if curve.closed:
                    d = (k2 - k) % m
                    lo = k if d == 1 else (k2 if d == m - 1 else None)
                else:
                    lo = k if k2 == k + 1 else (k2 if k2 == k - 1 else None)
                if lo is not None:
                    chords[i] = float(curve.angles[lo])
    smooth = []
    for j in range(n):
        if not at[j]:
            continue
        end_error = 0.0
        interior = False
        for c, k in at[j]:
            curve = curves[c]
            if curve.closed or 0 < k < len(curve.points) - 1:
                interior = True
            else:
                end_error += float(curve.angles[0] if k == 0 else curve.angles[-1])
        if interior or (end_error > 0.0 and _turn(exterior, j) <= end_error * TANGENT_SLACK):
            smooth.append(j)
    return tuple(smooth), chords
