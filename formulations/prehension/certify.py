"""Independent verification of a prehension search's certificate (issue 8, Deliver 1).

The search prunes by bounds and no-grip proofs (:mod:`bounds`).  Here every bound is re-derived by
another route and the claim is checked: *every candidate whose re-derived lower bound is below the
answer was solved (or reported as failed)*.  The other routes:

* edge triples: Lami shares from a linear solve ``[n1 n2] x = -n3``, not cross products; whether the
  normals span is read off the signs of ``x`` (only needed where the bound could be below the answer:
  for ``total`` the bound is the theorem ``Q <= 1``);
* triples of three vertices: barycentric coordinates by ``numpy.linalg.solve``, not Cramer's rule;
* no-grip proofs of triples with a vertex that the bounds alone would not rule out: a lattice over the
  admissible H (:func:`sampling.seeds`, the numpy evaluator) must find no admissible grip.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np

from optigrip.formulations.prehension import bounds, sampling

#: Relative slack of "cannot beat": the same as the search's tie tolerance.
REL = 1e-7


def _vertex_bound(features, objective: str) -> float:
    if not all(f.kind == "V" for f in features):
        if objective == "total":
            return 1.0
        E = [f.n for f in features if f.kind == "E"]
        if len(E) == 2:  # sigma_3 >= sin(g) / (sin(g) + 2 sin(g/2)) by the half-angle identity
            g = float(np.arctan2(abs(E[0][0] * E[1][1] - E[0][1] * E[1][0]), E[0] @ E[1]))
            return max(1.0 / 3.0, np.sin(g) / (np.sin(g) + 2 * np.sin(g / 2))) if g > 0 else 0.5
        return 1.0 / 3.0
    P = np.array([f.a for f in features])
    M = np.vstack([P.T, np.ones(3)])
    try:
        lam = np.linalg.solve(M, np.array([0.0, 0.0, 1.0]))
    except np.linalg.LinAlgError:
        return np.inf
    return float(np.abs(lam).sum()) if objective == "total" else float(max(np.abs(lam).max(), np.abs(lam).sum() / 3))


def _off_strip_excess(edges, idx: np.ndarray, sig: np.ndarray) -> np.ndarray:
    """:func:`bounds.off_strip_excess` by another route: ``H*`` from ``numpy.linalg.solve`` of
    ``sum sigma_i P_i(H) = G``, the strip distances ``g / |M^-1 w|`` by solves, and the contacts'
    diameter from the twelve end-point distances of the triple's three edge pieces."""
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
    Hs = np.linalg.solve(M, rhs[..., None])[..., 0]
    fr = np.einsum("mka,mka->mk", Hs[:, None, :] - A, e) / ee
    miss = np.maximum(np.maximum(lo - fr, fr - hi), 0.0) * ee                 # |e . (H - H*)| >= miss
    Minv_e = np.linalg.solve(M[:, None].repeat(3, axis=1), e[..., None])[..., 0]
    rho = (miss / np.linalg.norm(Minv_e, axis=2)).max(axis=1)
    ends = np.stack([A + lo[..., None] * e, A + hi[..., None] * e], axis=2)    # (m, 3, 2 ends, 2)
    pts = ends.reshape(len(idx), 6, 2)
    D = np.linalg.norm(pts[:, :, None] - pts[:, None, :], axis=-1).max(axis=(1, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = rho / ((1.0 - sig.min(axis=1)) * D)
    return np.where(np.isfinite(r), r * (1 - 1e-9), 0.0)


def verify(edges, vertices, outcome, objective: str, best: float, unit: float, sample: int = 6) -> dict:
    """Check the search's certificate independently; ``best`` is the answer in force units, ``unit`` W/mu.

    Returns ``{"verified": bool, "edge_needed": ..., "vertex_needed": ..., "unsolved_needed": [...]}``.
    """
    if outcome.edge_triples is None or not np.isfinite(best):
        return {"verified": None, "reason": "no answer to verify"}
    target = best / unit * (1 - REL)
    idx = outcome.edge_triples
    bad = []
    if len(idx) and (objective == "max" or target > 1.0):
        N = np.array([f.n for f in edges])[idx]
        sig = bounds.shares_by_solve(N)
        spans = np.isfinite(sig).all(axis=1)
        lb = np.ones(len(idx)) if objective == "total" else np.where(spans, np.nanmax(np.where(
            spans[:, None], sig, 0.0), axis=1), np.inf)
        need = spans & (lb < target)
        sub = np.flatnonzero(need)
        need[sub] = lb[sub] * (1.0 + _off_strip_excess(edges, idx[sub], sig[sub])) < target
        missing = need & ~outcome.edge_solved
        bad += [" + ".join(f"edge {edges[i].index}" for i in row) for row in idx[missing][:10]]
        edge_needed = int(need.sum())
    else:
        edge_needed = 0
    feats = list(edges) + list(vertices)
    vertex_needed = sampled = 0
    for combo in combinations(range(len(feats)), 3):
        if combo[2] < len(edges):
            continue
        fs = tuple(feats[k] for k in combo)
        if _vertex_bound(fs, objective) >= target:
            continue
        vertex_needed += 1
        key = tuple((f.kind, f.index) for f in fs)
        if key in outcome.vertex_done:
            continue
        # ruled out by a no-grip proof in the search: sampling must find no grip either
        sampled += 1
        if sampling.seeds(fs, objective, m=sample):
            bad.append(" + ".join(f"{'edge' if k == 'E' else 'vertex'} {i}" for k, i in key))
    return {"verified": not bad, "edge_needed": edge_needed, "vertex_needed": vertex_needed,
            "proofs_sampled": sampled, "unsolved_needed": bad[:10]}
