"""Independent verification of a prehension search's certificate (issue 8, Deliver 1).

The search prunes by bounds and no-grip proofs (:mod:`bounds`).  Here every bound is re-derived by
another route and the claim is checked: *every candidate whose re-derived lower bound is below the
answer was solved (or reported as failed)*.  The other routes:

* edge triples: Lami shares from a linear solve ``[n1 n2] x = -n3``, not cross products; whether the
  normals span is read off the signs of ``x`` (only needed where the bound could be below the answer:
  for ``total`` the bound is the theorem ``Q <= 1``);
* triples of three vertices: barycentric coordinates by ``numpy.linalg.solve``, not Cramer's rule;
* no-grip proofs of triples with a vertex that the bounds alone would not rule out: a lattice over the
  admissible H (:func:`sampling.seeds`, the numpy evaluator) must find no admissible grip.  A proof that
  holds only within the input's own precision (directions within the rounding of the coordinates of one
  closed half-plane, :func:`geometry.normal_uncertainty`: parts far from the origin) is degenerate in the
  user's drawing but may have sliver grips in its rounded numbers; there sampling must find no grip that
  beats the answer.
"""
from __future__ import annotations

import math
from itertools import product

import numpy as np

from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.prehension import bounds, sampling

#: Relative slack of "cannot beat": the same as the search's tie tolerance.
REL = 1e-7


def _sin_bounds(c: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of ``sin(c + t)``, ``|t| <= h``: ``sin c cos t + cos c sin t`` with ``cos t in [cos h, 1]``."""
    sh = np.where(h >= np.pi / 2, 1.0, np.sin(np.minimum(h, np.pi / 2)))
    a, b = np.sin(c) * np.cos(h), np.sin(c)
    spread = np.abs(np.cos(c)) * sh
    return np.clip(np.minimum(a, b) - spread, -1, 1), np.clip(np.maximum(a, b) + spread, -1, 1)


def _arc_bound(feats, idx: np.ndarray, objective: str, cells: int) -> np.ndarray:
    """:func:`arc_bounds.arc_lower_bounds` by another route: cells by centre and half-width, ``sin``
    bounded by the addition formula, ``|lam|`` from ``numpy.linalg`` (det and solve) at the corners."""
    out = np.full(len(idx), np.inf)
    if not len(idx):
        return out
    kinds = np.array([f.kind == "V" for f in feats])
    centre, half, pts, dirs = [], [], [], []
    for f in feats:
        if f.kind == "E":
            centre.append(np.arctan2(f.n[1], f.n[0]))
            half.append(0.0)
        else:
            w = np.arccos(np.clip(f.na @ f.nb, -1, 1))
            centre.append(np.arctan2(f.na[1], f.na[0]) + w / 2)
            half.append(w / 2)
        pts.append(f.a)
        dirs.append(f.e if f.kind == "E" else np.zeros(2))
    centre, half, pts, dirs = map(np.asarray, (centre, half, pts, dirs))
    lo = np.array([f.lo if f.kind == "E" else 0.0 for f in feats])
    hi = np.array([f.hi if f.kind == "E" else 0.0 for f in feats])
    V = kinds[idx]
    for pattern in {tuple(r) for r in V}:
        rows = np.flatnonzero((V == pattern).all(axis=1))
        v = np.array(pattern)
        if not v.any():
            continue
        R = idx[rows]                                                         # (m, 3)
        C = np.array(list(product(*[range(cells)] * 3)), dtype=float)        # (C, 3): one cell per column
        cc = np.where(v, centre[R][:, None] - half[R][:, None] + (2 * C + 1) * half[R][:, None] / cells,
                      centre[R][:, None])                                     # (m, C, 3)
        hh = np.where(v, half[R][:, None] / cells, 0.0) * np.ones_like(cc)
        corners = np.array(list(product((0.0, 1.0), repeat=3)))
        span = (hi[R] - lo[R])[:, None, None]
        fr = lo[R][:, None, None] + (C[None, :, None] + corners[None, None]) * span / cells     # (m, C, 8, 3)
        P = pts[R][:, None, None] + np.where(v, 0.0, fr)[..., None] * dirs[R][:, None, None]  # (m, C, 8, 3, 2)
        Mx = np.concatenate([np.swapaxes(P, -1, -2), np.ones(P.shape[:-2] + (1, 3))], axis=-2)
        det = np.linalg.det(Mx)
        good = np.abs(det) > 0
        lam = np.zeros(det.shape + (3,))
        rhs = np.zeros((int(good.sum()), 3, 1))
        rhs[:, 2] = 1.0
        lam[good] = np.linalg.solve(Mx[good], rhs)[..., 0]
        N = lam * det[..., None]
        n_ok = (N > 0).all(axis=-2) | (N < 0).all(axis=-2)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            al = np.where(n_ok, np.abs(N).min(axis=-2) / np.abs(det).max(axis=-1)[..., None], 0.0)
            al = np.nan_to_num(al, nan=0.0, posinf=0.0)
            sb = [_sin_bounds(cc[..., (i + 2) % 3] - cc[..., (i + 1) % 3], hh[..., (i + 2) % 3] + hh[..., (i + 1) % 3])
                  for i in range(3)]
            smin, smax = np.stack([x[0] for x in sb], -1), np.stack([x[1] for x in sb], -1)
            best = np.full(len(rows), np.inf)
            for o in (1, -1):
                s_lo, s_hi = (np.maximum(smin, 0), smax) if o > 0 else (np.maximum(-smax, 0), -smin)
                ok = (s_hi > 0).all(axis=-1)
                sig_lo = np.nan_to_num(s_lo / (s_hi.sum(-1, keepdims=True) - s_hi + s_lo), nan=0.0)
                sig_hi = s_hi / (s_lo.sum(-1, keepdims=True) - s_lo + s_hi)
                tau = np.maximum(np.maximum(1.0, al.sum(-1)), np.nan_to_num(al / sig_hi, nan=0.0).max(-1))
                val = tau if objective == "total" else np.maximum(np.maximum(sig_lo.max(-1), 1 / 3) * tau,
                                                                  al.max(-1))
                if objective == "max" and v.sum() == 1:
                    e1, e2 = np.flatnonzero(~v)
                    g = np.arccos(np.clip(np.cos(centre[R][:, e1] - centre[R][:, e2]), -1, 1))
                    val = np.maximum(val, (np.cos(g / 2) / (1 + np.cos(g / 2)))[:, None])
                best = np.minimum(best, np.where(ok, val, np.inf).min(axis=1))
        out[rows] = best * (1 - 1e-9)
    return out


def _off_strip_excess(edges, idx: np.ndarray, sig: np.ndarray) -> np.ndarray:
    """:func:`bounds.off_strip_excess` by another route: ``H*`` from ``numpy.linalg.inv`` applied to
    ``sum sigma_i P_i(H) = G``, the strip distances ``g / |M^-1 w|`` with the same inverse, and the
    contacts' diameter from a table of end-point distances filled pair by pair."""
    if not len(idx):
        return np.zeros(0)
    A = np.array([f.a for f in edges])[idx]                     # (m, 3, 2)
    e = np.array([f.e for f in edges])[idx]
    lo, hi = np.array([f.lo for f in edges])[idx], np.array([f.hi for f in edges])[idx]
    ee = (e * e).sum(axis=2)
    uu = e[..., :, None] * e[..., None, :] / ee[..., None, None]             # (m, 3, 2, 2)
    M = (sig[..., None, None] * uu).sum(axis=1)
    # sum sigma_i (a_i + uu_i (H - a_i)) = 0  <=>  M H = sum sigma_i (uu_i a_i - a_i)
    rhs = (sig[..., None] * (np.einsum("mkab,mkb->mka", uu, A) - A)).sum(axis=1)
    Minv = np.linalg.inv(M)
    Hs = np.einsum("mab,mb->ma", Minv, rhs)
    fr = np.einsum("mka,mka->mk", Hs[:, None, :] - A, e) / ee
    miss = np.maximum(np.maximum(lo - fr, fr - hi), 0.0) * ee                 # |e . (H - H*)| >= miss
    Minv_e = np.einsum("mab,mkb->mka", Minv, e)
    rho = (miss / np.hypot(Minv_e[..., 0], Minv_e[..., 1])).max(axis=1)
    # largest end-point distance of every pair of edge pieces, pair by pair (n^2 small loops)
    ends = [(f.a + f.lo * f.e, f.a + f.hi * f.e) for f in edges]
    table = np.zeros((len(edges), len(edges)))
    for p in range(len(edges)):
        for q in range(p + 1, len(edges)):
            table[p, q] = table[q, p] = max(math.dist(x, y) for x in ends[p] for y in ends[q])
    i, j, k = idx[:, 0], idx[:, 1], idx[:, 2]
    D = np.maximum(np.maximum(table[i, j], table[j, k]), table[i, k])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = rho / ((1.0 - sig.min(axis=1)) * D)
    return np.where(np.isfinite(r), r * (1 - 1e-9), 0.0)


def verify(edges, vertices, outcome, objective: str, best: float, unit: float, sample: int = 6) -> dict:
    """Check the search's certificate independently; ``best`` is the answer in force units, ``unit`` W/mu.

    Returns ``{"verified": bool, "edge_needed": ..., "vertex_needed": ..., "unsolved_needed": [...]}``.
    """
    if outcome.edge_triples is None or not np.isfinite(best):
        return {"verified": None, "reason": "no answer to verify"}
    # "cannot beat" up to the tie tolerance or the input's own rounding (features' normal uncertainty)
    rel = max(REL, 4.0 * max((f.tol for f in list(edges) + list(vertices)), default=0.0))
    target = best / unit * (1 - rel)
    idx = outcome.edge_triples
    bad = []
    if len(idx) and (objective == "max" or target > 1.0):
        N = np.array([f.n for f in edges])[idx]
        sig = bounds.shares_by_solve(N)
        spans = np.isfinite(sig).all(axis=1)
        lb = np.ones(len(idx)) if objective == "total" else np.where(spans, np.nanmax(np.where(
            spans[:, None], sig, 0.0), axis=1), np.inf)
        need = spans & (lb < target)
        # the search's empty-strip proofs, re-derived from another pair of strips, then the off-strip bound
        sub = np.flatnonzero(need & ~outcome.edge_solved)
        need[sub] &= ~bounds.empty_strips(EdgeArrays.of(edges), idx[sub], first=1)
        sub = np.flatnonzero(need)
        need[sub] = lb[sub] * (1.0 + _off_strip_excess(edges, idx[sub], sig[sub])) < target
        missing = need & ~outcome.edge_solved
        edge_within = 0
        for row in idx[missing]:
            fs = tuple(edges[i] for i in row)
            if bounds.halfplane_proof(fs):
                # normals in one closed half-plane within the span floor or the input's rounding (an
                # anti-parallel pair turned and moved far from the origin is not exactly anti-parallel in
                # its numbers, so the shares exist): sliver grips may exist there, none may beat the answer
                edge_within += 1
                found = sampling.seeds(fs, objective, m=sample)
                if not found or 1.0 / found[0][0] >= target:
                    continue
            bad.append(" + ".join(f"edge {f.index}" for f in fs))
        edge_needed = int(need.sum())
    else:
        edge_needed, edge_within = 0, 0
    feats = list(edges) + list(vertices)
    vidx = bounds.index_triples(len(feats))
    vidx = vidx[vidx[:, 2] >= len(edges)] if len(vidx) else vidx
    floor = 1.0 if objective == "total" else 1.0 / 3.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):   # degenerate cells are masked
        rb = np.full(len(vidx), floor) if floor >= target else _arc_bound(feats, vidx, objective, 1)
        for cells in (3, 6):
            low = np.flatnonzero(rb < target)
            rb[low] = np.maximum(rb[low], _arc_bound(feats, vidx[low], objective, cells))
    vertex_needed, sampled, bound_sampled, within = int((rb < target).sum()), 0, 0, edge_within
    proved = getattr(outcome, "vertex_proved", frozenset())
    for row in vidx[rb < target]:
        fs = tuple(feats[k] for k in row)
        key = tuple((f.kind, f.index) for f in fs)
        if key in outcome.vertex_done:
            continue
        found = sampling.seeds(fs, objective, m=sample)
        if key in proved:  # ruled out by a no-grip proof in the search: sampling must find no grip either
            sampled += 1
            ok = not found
            if found and bounds.halfplane_proof(fs) and not bounds.halfplane_proof(fs, floor_only=True):
                within += 1  # degenerate only within the input's rounding: sliver grips may not beat the answer
                ok = 1.0 / found[0][0] >= target
        else:  # pruned at the stop by a bound this route re-derives lower: no sample may beat the answer
            bound_sampled += 1
            ok = not found or 1.0 / found[0][0] >= target
        if not ok:
            bad.append(" + ".join(f"{'edge' if k == 'E' else 'vertex'} {i}" for k, i in key))
    return {"verified": not bad, "edge_needed": edge_needed, "vertex_needed": vertex_needed,
            "proofs_sampled": sampled, "bounds_sampled": bound_sampled, "proofs_within_input_precision": within,
            "normal_uncertainty": max((f.tol for f in feats), default=0.0), "unsolved_needed": bad[:10]}
