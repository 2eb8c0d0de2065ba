"""Independent re-verification of the pruned search's certificates (used by the check, not the search).

The search discards a quadruple with a dual point ``(p, alpha, beta)`` per fraction cell (see
:mod:`.bounds` for the proof that ``|p| / g`` bounds every grip of the cell below).  Here the finger
normals, the fraction intervals after the margin and the torque boxes are recomputed from the raw
vertices and G with plain numpy (not through :class:`~models.polygon.Polygon` or the search's
:class:`~.pruned.Edges`), the cells are rebuilt from their index, and ``g`` is evaluated again; every
discarded quadruple must have every cell's value at or above the answer.

Quadruples discarded because no torque in their box gives strict closure (:func:`verify_no_closure`) are
re-checked by evaluating the four signed determinants with ``numpy.linalg.det`` at the 16 corners of the
torque box (each determinant is linear in the torques, so its maximum over the box is at a corner).
"""
from __future__ import annotations

from itertools import product

import numpy as np

from optigrip.formulations.agreement import ROUNDOFF_UNITS, input_roundoff


def _edge_geometry(vertices, center, margin: float):
    """Inward normals, torque at both fraction ends per unit fraction, and fraction limits per edge,
    torques in units of the largest vertex distance."""
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(center, dtype=float)
    # the shoelace sum in a frame at the part (raw coordinates far from the origin cancel catastrophically:
    # at 4e8 part sizes the products are 1e17 and the area's sign is noise); differences are exact
    o = 0.5 * (v.min(axis=0) + v.max(axis=0))
    v, c = v - o, c - o
    e = np.roll(v, -1, axis=0) - v
    length = np.hypot(e[:, 0], e[:, 1])
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    turn = 1.0 if area2 > 0 else -1.0
    normal = turn * np.c_[-e[:, 1], e[:, 0]] / length[:, None]  # left of the edge for counter-clockwise
    unit = max(float(np.max(np.hypot(*(v[:, None, :] - v[None, :, :]).transpose(2, 0, 1)))), 1e-300)
    rel = v - c
    t_start = (rel[:, 0] * normal[:, 1] - rel[:, 1] * normal[:, 0]) / unit
    t_step = (e[:, 0] * normal[:, 1] - e[:, 1] * normal[:, 0]) / unit
    frac = margin / length
    return normal, t_start, t_step, frac, 1.0 - frac


def _value(d, lo, hi, w, objective: str) -> np.ndarray:
    p = w[..., :2]
    a, b = np.clip(w[..., 2], 0, None), np.clip(w[..., 3], 0, None)
    r = (d[..., 0] * p[..., None, 0] + d[..., 1] * p[..., None, 1]) - a[..., None] * lo + b[..., None] * hi
    r = np.clip(r, 0, None)
    g = r.max(-1) if objective == "total" else r.sum(-1)
    n = np.hypot(p[..., 0], p[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(g > 0, n / np.where(g > 0, g, 1.0), np.where(n > 0, np.inf, 0.0))


def verify_stage(vertices, center, margin: float, edges, witnesses, cells: int, objective: str,
                 answer: float, rtol: float = 1e-7) -> tuple[int, float]:
    """``(violations, least value)`` of one stage: ``edges`` rows of polygon edge indices ``(m, 4)``,
    ``witnesses`` ``(m, 4)`` (whole box) or ``(m, k^4, 4)`` (a ``k``-split in fractions, cells in
    ``itertools.product`` order)."""
    if len(edges) == 0:
        return 0, np.inf
    normal, ts, tk, flo, fhi = _edge_geometry(vertices, center, margin)
    E = np.asarray(edges, dtype=int)
    d, ts, tk, flo, fhi = normal[E], ts[E], tk[E], flo[E], fhi[E]
    if cells == 1:
        ends = np.stack([ts + flo * tk, ts + fhi * tk])
        val = _value(d, ends.min(0), ends.max(0), witnesses, objective)
    else:
        k = round(cells ** 0.25)
        idx = np.array(list(product(range(k), repeat=4)), dtype=float)[None]
        a0 = flo[:, None] + idx * ((fhi - flo) / k)[:, None]
        a1 = flo[:, None] + (idx + 1) * ((fhi - flo) / k)[:, None]
        t0, t1 = ts[:, None] + a0 * tk[:, None], ts[:, None] + a1 * tk[:, None]
        val = _value(d[:, None], np.minimum(t0, t1), np.maximum(t0, t1), witnesses, objective).min(axis=1)
    rtol = max(rtol, ROUNDOFF_UNITS * input_roundoff(vertices))  # the part's own numbers, far from the origin
    return int(np.sum(val < answer * (1 - rtol))), float(val.min())


def verify_no_closure(vertices, center, margin: float, edges) -> int:
    """How many of ``edges`` (rows of polygon edge indices ``(m, 4)``) could after all be in strict
    closure in some orientation: every ``s (-1)^m det(others_m)`` positive at some corner of the torque
    box (0 is the expected answer)."""
    if len(edges) == 0:
        return 0
    normal, ts, tk, flo, fhi = _edge_geometry(vertices, center, margin)
    E = np.asarray(edges, dtype=int)
    d, ends = normal[E], np.stack([ts[E] + flo[E] * tk[E], ts[E] + fhi[E] * tk[E]])  # ends (2, m, 4)
    corners = np.array(list(product((0, 1), repeat=4)))  # (16, 4)
    tau = ends.transpose(1, 2, 0)[:, np.arange(4)[None, :], corners]  # (m, 16, 4): finger k at its end c_k
    w = np.concatenate([np.broadcast_to(d[:, None], tau.shape + (2,)), tau[..., None]], axis=-1)  # (m,16,4,3)
    dets = np.stack([(-1) ** k * np.linalg.det(np.delete(w, k, axis=2)) for k in range(4)], axis=-1)
    top = [np.max(s * dets, axis=1) for s in (1, -1)]  # (m, 4): max over the corners
    return int(np.sum(np.all(top[0] > 0, axis=1) | np.all(top[1] > 0, axis=1)))
