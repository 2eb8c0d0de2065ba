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
        missing = need & ~outcome.edge_solved
        bad += [" + ".join(f"edge {edges[i].index}" for i in row) for row in idx[missing][:10]]
        edge_needed = int(need.sum())
    else:
        edge_needed = 0
    feats = list(edges) + list(vertices)
    vertex_needed = sampled = within = 0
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
        found = sampling.seeds(fs, objective, m=sample)
        if found and not bounds.halfplane_proof(fs, floor_only=True):
            within += 1
            found = [sc for sc, _ in found if 1.0 / sc <= best / unit * (1 + REL)]  # force = 1 / score (W/mu)
        if found:
            bad.append(" + ".join(f"{'edge' if k == 'E' else 'vertex'} {i}" for k, i in key))
    return {"verified": not bad, "edge_needed": edge_needed, "vertex_needed": vertex_needed,
            "proofs_sampled": sampled, "proofs_within_input_precision": within,
            "normal_uncertainty": max((f.tol for f in feats), default=0.0), "unsolved_needed": bad[:10]}
