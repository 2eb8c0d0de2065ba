"""Sampling over the admissible H of a feature triple: NLP start points for the search, and the
independent dense-sampling-plus-refinement check for triples with reflex vertices (no closed form).

For each side pattern of the vertices the admissible H form a convex polygon
(:func:`analytic.region`); it is fan-triangulated and sampled on a barycentric lattice, so thin or
far-reaching regions are covered as well as compact ones.  Numpy only; nothing here is shared with
the NLP's expressions.
"""
from __future__ import annotations

from itertools import product

import numpy as np

from optigrip.formulations.prehension.analytic import Analytic, region, triple_quality

#: Half-width of the near box sampled besides the whole region (local frame: the part's diameter is 1).
NEAR = 1.5


def lattice(m: int) -> np.ndarray:
    """Barycentric lattice points of a triangle, ``(m+1)(m+2)/2`` rows of 3 weights."""
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1))
    keep = (i + j) <= m
    i, j = i[keep], j[keep]
    return np.c_[i, j, m - i - j] / m


def region_points(poly, m: int) -> np.ndarray:
    """Points of a convex polygon: lattice points of its fan triangles."""
    W = lattice(m)
    P = np.array(poly)
    tris = [np.array([P[0], P[k], P[k + 1]]) for k in range(1, len(P) - 1)]
    return np.vstack([W @ T for T in tris])


def side_patterns(features):
    return list(product((1.0, -1.0), repeat=sum(f.kind == "V" for f in features)))


def score(Q, sigma, objective: str):
    return Q if objective == "total" else Q / sigma.max(axis=-1)


def seeds(features, objective: str = "total", m: int = 8, G=(0.0, 0.0)) -> list[tuple[float, np.ndarray]]:
    """Best sample of every (side pattern, sign pattern of lambda) cell, best first: ``[(score, H)]``."""
    out = []
    for sides in side_patterns(features):
        # the whole region (clipped far away) and its part near the plate: a region reaching far out
        # would otherwise put every lattice point far from the plate, where the optimum rarely is
        polys = [p for p in (region(features, sides), region(features, sides, box=NEAR)) if p]
        if not polys:
            continue
        H = np.vstack([region_points(p, m) for p in polys])
        Q, _, sigma, lam, *_ = triple_quality(features, H, G)
        sc = score(Q, sigma, objective)
        ok = sc > 0
        if not ok.any():
            continue
        cell = np.sign(lam[ok]) @ np.array([1.0, 3.0, 9.0])
        idx = np.flatnonzero(ok)
        for c in np.unique(cell):
            sel = idx[cell == c]
            k = sel[np.argmax(sc[sel])]
            out.append((float(sc[k]), H[k]))
    out.sort(key=lambda s: -s[0])
    return out


def refine(features, H0, objective: str = "total", G=(0.0, 0.0)) -> tuple[float, np.ndarray]:
    """Local refinement of a sampled grip: SLSQP (finite differences) on the numpy max-min in
    epigraph form with the sample's side pattern and orientation kept; returns ``(score, H)``."""
    Q0, sides0, sigma0, lam0, _, D0 = triple_quality(features, np.asarray(H0)[None, :], G)
    s0 = float(score(Q0, sigma0, objective)[0])
    sides = [sd for f, sd in zip(features, sides0[0]) if f.kind == "V"]
    o = np.sign(D0[0, 1, 0] * D0[0, 2, 1] - D0[0, 1, 1] * D0[0, 2, 0])

    def cons(x):
        H = x[:2]
        _, _, sigma, lam, _, D = triple_quality(features, H[None, :], G, tol=np.inf, sides=sides)
        sigma, lam, D = sigma[0], lam[0], D[0]
        # max: rows k of t sigma_k |lam_i| <= sigma_i
        scale = np.ones((1, 1)) if objective == "total" else sigma[:, None]
        rows = [sigma[None, :] - x[2] * scale * lam[None, :], sigma[None, :] + x[2] * scale * lam[None, :]]
        rows.append([o * (D[(i + 1) % 3, 0] * D[(i + 2) % 3, 1] - D[(i + 1) % 3, 1] * D[(i + 2) % 3, 0])
                     for i in range(3)])
        vs = iter(sides)
        for f in features:
            if f.kind == "E":
                fr = (H - f.a) @ f.e / (f.e @ f.e)
                rows.append([fr - f.lo, f.hi - fr])
            else:
                rows.append(next(vs) * np.linalg.solve(np.column_stack([f.na, f.nb]), H - f.a))
        out = np.concatenate([np.ravel(r) for r in rows])
        return np.where(np.isfinite(out), out, -1.0)

    from scipy.optimize import minimize  # imported here: loading the family must stay cheap

    res = minimize(lambda x: -x[2], np.r_[H0, s0], jac=lambda x: np.array([0.0, 0.0, -1.0]), method="SLSQP",
                   constraints=[{"type": "ineq", "fun": cons}], options={"maxiter": 200, "ftol": 1e-14})
    Q, _, sigma, *_ = triple_quality(features, res.x[None, :2], G, tol=1e-7)
    return float(score(Q, sigma, objective)[0]), res.x[:2]


def dense_sampling(features, objective: str = "total", m: int = 40, refine_best: int = 6,
                   G=(0.0, 0.0)) -> Analytic:
    """Dense lattice over every side pattern's region, then :func:`refine` from the best cells."""
    found = seeds(features, objective, m, G)
    if not found:
        return Analytic(0.0, "dense-sampling", details={"lattice": m})
    best = found[0]
    for _s0, H0 in found[:refine_best]:
        s1, H1 = refine(features, H0, objective, G)
        if s1 > best[0]:
            best = (s1, H1)
    Q, sides, sigma, *_ = triple_quality(features, best[1][None, :], G)
    return Analytic(float(Q[0]), "dense-sampling", best[1], sigma=sigma[0],
                    details={"cells": len(found), "lattice": m, "sides": sides[0].tolist()})
