"""Wrench-space geometry the figures draw, recomputed here with numpy (not taken from the families' code).

Paper 001's face distances D_m(τ4), the closure sign test and ε(τ4) are what the fourth-finger curve
plots; the tests check them against the paper's printed numbers and against qhull.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np


def face_distances(w: np.ndarray) -> np.ndarray:
    """Distance from the origin to the plane of each face of the tetrahedron of the 4 wrenches ``w``.

    Entry m is the face opposite wrench m (through the other three, in index order).
    """
    out = np.empty(4)
    for m in range(4):
        a, b, c = (w[i] for i in range(4) if i != m)
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n)
        out[m] = abs(float(n @ a)) / norm if norm > 0 else 0.0
    return out


def closes(w: np.ndarray) -> bool:
    """Force closure: (−1)^m det(others) has one strict sign for all m (origin inside the hull)."""
    dets = np.array([(-1) ** m * np.linalg.det(np.delete(w, m, axis=0)) for m in range(4)])
    scale = max(1.0, float(np.abs(dets).max()))
    return bool(np.all(dets > 1e-12 * scale) or np.all(dets < -1e-12 * scale))


def epsilon_curve(wrenches: Sequence[Sequence[float]], free: int, taus: np.ndarray, weight: float = 1.0):
    """Face distances D_m(τ) (shape len(taus) x 4) and ε(τ) (0 where the grip does not close).

    ``weight`` is λ: the free wrench's third entry is λ·τ.  Vectorised over τ; the same formulas as
    :func:`face_distances` and :func:`closes`.
    """
    taus = np.asarray(taus, dtype=float)
    w = np.repeat(np.array(wrenches, dtype=float)[None], len(taus), axis=0)
    w[:, free, 2] = weight * taus
    dist = np.empty((len(taus), 4))
    dets = np.empty((len(taus), 4))
    for m in range(4):
        others = [i for i in range(4) if i != m]
        a, b, c = (w[:, i] for i in others)
        n = np.cross(b - a, c - a)
        norm = np.linalg.norm(n, axis=1)
        dist[:, m] = np.where(norm > 0, np.abs(np.einsum("ij,ij->i", n, a)) / np.where(norm > 0, norm, 1), 0.0)
        dets[:, m] = (-1) ** m * np.linalg.det(w[:, others])
    scale = np.maximum(1.0, np.abs(dets).max(axis=1, keepdims=True))
    close = np.all(dets > 1e-12 * scale, axis=1) | np.all(dets < -1e-12 * scale, axis=1)
    return dist, np.where(close, dist.min(axis=1), 0.0)


def interval(value: Any) -> tuple[float, float] | None:
    """(lo, hi) from a [lo, hi] pair whose ends may be None/±inf; None when absent or empty."""
    if value is None:
        return None
    if isinstance(value, dict):
        value = (value.get("lower", value.get("lo")), value.get("upper", value.get("hi")))
    if len(value) == 2 and not isinstance(value[0], (list, tuple)):
        lo, hi = (-math.inf if value[0] is None else float(value[0]), math.inf if value[1] is None else float(value[1]))
        return (lo, hi) if lo <= hi else None
    return None
