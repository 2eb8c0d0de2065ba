"""Regenerate ``forces_reference.json``: random fixed grasps (3 and 4 contacts on random convex polygons)
and their least friction μ*, computed by bisection over qhull's closure test (the origin strictly inside
the hull of the primitive wrenches) — no code of optigrip's forces family is used.

Run: ``python tests/forces/data/make_forces_reference.py`` (writes the JSON beside this script).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull, QhullError


def polygon(rng, n):
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        if np.diff(np.r_[ang, ang[0] + 2 * np.pi]).max() < 0.9 * np.pi and np.diff(ang).min() > 0.05:
            break
    return np.c_[1.3 * np.cos(ang), 0.8 * np.sin(ang)]


def wrenches(P, N, mu, G):
    rows = []
    for p, n in zip(P, N):
        t = np.array([-n[1], n[0]])
        for d in (n + mu * t, n - mu * t):
            r = p - G
            rows.append([d[0], d[1], r[0] * d[1] - r[1] * d[0]])
    return np.array(rows)


def closes(W) -> bool:
    try:
        h = ConvexHull(W)
    except QhullError:
        return False
    return bool(np.all(h.equations[:, -1] < -1e-13))


def mu_star(P, N, G) -> float | None:
    hi = 1e-3
    while not closes(wrenches(P, N, hi, G)):
        hi *= 2
        if hi > 1e4:
            return None
    lo = 0.0
    while hi - lo > 1e-11 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if closes(wrenches(P, N, mid, G)) else (mid, hi)
    return hi


def main():
    rng = np.random.default_rng(2326)
    cases = []
    while len(cases) < 12:
        V = polygon(rng, int(rng.integers(5, 9)))
        n = len(V)
        k = 3 if len(cases) < 6 else 4
        edges = sorted(rng.choice(n, size=k, replace=False).tolist())
        ats = rng.uniform(0.05, 0.95, k).tolist()
        P = np.array([V[e] + a * (V[(e + 1) % n] - V[e]) for e, a in zip(edges, ats)])
        T = np.array([(V[(e + 1) % n] - V[e]) / np.linalg.norm(V[(e + 1) % n] - V[e]) for e in edges])
        N = np.c_[-T[:, 1], T[:, 0]]  # counter-clockwise polygon: the left normal points inside
        G = V.mean(axis=0)
        mu = mu_star(P, N, G)
        if mu is None or mu > 20:
            continue
        cases.append({"vertices": V.tolist(), "center_of_mass": G.tolist(),
                      "fingers": [{"edge": e, "at": a} for e, a in zip(edges, ats)], "mu_star": mu})
    out = Path(__file__).with_name("forces_reference.json")
    out.write_text(json.dumps({"method": "bisection over qhull closure (scipy.spatial.ConvexHull), rel 1e-11",
                               "cases": cases}, indent=1))


if __name__ == "__main__":
    main()
