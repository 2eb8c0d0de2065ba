"""Independent analytic and sampling solutions of three-finger prehension (docs/theory.md §2), in numpy.

Written apart from :mod:`nlp` (no shared formula code): barycentric coordinates by Cramer's rule on
3x3 determinants, cone membership by solving in the cone's basis, the closed form ``H*`` in plain
floats.  All values are *qualities* ``Q`` (``total force = W / (mu Q)``); the local frame has G at
the origin (see :mod:`geometry`).

* :func:`edge_closed_form` — ``H* = M^-1 (G - sum sigma_i n_i n_i^T a_i)``; optimal when it projects
  onto all three edges (then ``Q = 1``, the bound).
* :func:`edge_triple` — closed form, else the boundary enumeration with quadratic roots.
* :func:`antiparallel` — the bound ``2 max(a, b) / (a + b)`` and the exact 1-D reduction when it is
  not attained (for fixed finger 1 the other two are best at an edge end or where their load vanishes).
* :func:`dense_sampling` — grid over H plus zoom refinement, for triples with reflex vertices.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from optigrip.formulations.prehension.geometry import clip_halfplane

TOL = 1e-9


@dataclass(frozen=True)
class Analytic:
    """An analytic optimum: quality, the grip (H or fractions), and how it was found."""

    Q: float
    method: str
    H: np.ndarray | None = None
    fractions: tuple | None = None
    sigma: np.ndarray | None = None
    details: dict = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        return self.Q > 0


INFEASIBLE = Analytic(0.0, "empty-region")


# --- shared numerics of this module ----------------------------------------------------------------
def barycentric(P: np.ndarray, G=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """``(lam, det)`` of G w.r.t. the triangles ``P`` (shape (N, 3, 2)) by Cramer's rule."""
    M = np.ones((len(P), 3, 3))
    M[:, 0, :] = P[:, :, 0]
    M[:, 1, :] = P[:, :, 1]
    det = np.linalg.det(M)
    lam = np.empty((len(P), 3))
    for i in range(3):
        Mi = M.copy()
        Mi[:, 0, i], Mi[:, 1, i] = G[0], G[1]
        lam[:, i] = np.linalg.det(Mi)
    with np.errstate(divide="ignore", invalid="ignore"):
        return lam / det[:, None], det


def quality(sigma: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """``min_i sigma_i / |lam_i|`` row-wise (0 where undefined)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.min(sigma / np.abs(lam), axis=-1)
    return np.where(np.isfinite(q), q, np.where(np.isnan(q), 0.0, q))


def triple_quality(features, H, G=(0.0, 0.0), tol: float = 1e-9, sides=None):
    """Quality of grips ``H`` (shape (N, 2)) on any three features, with per-finger sides and forces.

    Returns ``(Q, sides, sigma, lam, P, D)``; ``Q = 0`` where the grip is not admissible.  ``sides``
    (one +1/-1 per vertex feature) imposes the side of H instead of reading it off H.
    """
    forced = None if sides is None else iter(sides)
    H = np.atleast_2d(np.asarray(H, dtype=float))
    N = len(H)
    P, D = np.zeros((N, 3, 2)), np.zeros((N, 3, 2))
    ok = np.ones(N, dtype=bool)
    side_k = np.zeros((N, 3))
    for k, f in enumerate(features):
        if f.kind == "E":
            fr = (H - f.a) @ f.e / float(f.e @ f.e)
            P[:, k] = f.a + fr[:, None] * f.e
            D[:, k] = f.n
            ok &= (fr >= f.lo - tol) & (fr <= f.hi + tol)
        else:
            r = H - f.a
            coef = np.linalg.solve(np.column_stack([f.na, f.nb]), r.T).T  # r = c0 na + c1 nb
            dist = np.linalg.norm(r, axis=1)
            ahead = (coef >= -tol * dist[:, None]).all(axis=1)
            behind = (coef <= tol * dist[:, None]).all(axis=1)
            if forced is None:
                ok &= (ahead | behind) & (dist > 1e-12)
                side_k[:, k] = np.where(ahead, 1.0, -1.0)
            else:
                side_k[:, k] = next(forced)
                ok &= np.where(side_k[:, k] > 0, ahead, behind) & (dist > 1e-12)
            P[:, k] = f.a
            with np.errstate(divide="ignore", invalid="ignore"):
                D[:, k] = side_k[:, k, None] * r / dist[:, None]
    c = np.stack([D[:, (i + 1) % 3, 0] * D[:, (i + 2) % 3, 1] - D[:, (i + 1) % 3, 1] * D[:, (i + 2) % 3, 0]
                  for i in range(3)], axis=1)
    ok &= (c > tol).all(axis=1) | (c < -tol).all(axis=1)
    s = np.abs(c)
    with np.errstate(divide="ignore", invalid="ignore"):  # rows with no spanning directions are not ok anyway
        sigma = s / s.sum(axis=1, keepdims=True)
    lam, _ = barycentric(P, G)
    Q = np.where(ok, quality(sigma, lam), 0.0)
    return Q, side_k, sigma, lam, P, D


# --- edge triples ----------------------------------------------------------------------------------
def edge_closed_form(features, G=(0.0, 0.0)):
    """``(H*, fractions, sigma)`` in plain floats, or None when the normals do not positively span."""
    (a1, e1, n1), (a2, e2, n2), (a3, e3, n3) = ((f.a, f.e, f.n) for f in features)
    c1 = n2[0] * n3[1] - n2[1] * n3[0]
    c2 = n3[0] * n1[1] - n3[1] * n1[0]
    c3 = n1[0] * n2[1] - n1[1] * n2[0]
    if not ((c1 > TOL and c2 > TOL and c3 > TOL) or (c1 < -TOL and c2 < -TOL and c3 < -TOL)):
        return None
    s = abs(c1) + abs(c2) + abs(c3)
    sig = (abs(c1) / s, abs(c2) / s, abs(c3) / s)
    m00 = m01 = m11 = r0 = r1 = 0.0
    for sg, (a, n) in zip(sig, ((a1, n1), (a2, n2), (a3, n3))):
        ux, uy = -n[1], n[0]
        m00 += sg * ux * ux
        m01 += sg * ux * uy
        m11 += sg * uy * uy
        k = sg * (n[0] * a[0] + n[1] * a[1])
        r0 += k * n[0]
        r1 += k * n[1]
    r0, r1 = G[0] - r0, G[1] - r1
    det = m00 * m11 - m01 * m01
    hx, hy = (m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
    fr = tuple(((hx - a[0]) * e[0] + (hy - a[1]) * e[1]) / (e[0] * e[0] + e[1] * e[1])
               for a, e in ((a1, e1), (a2, e2), (a3, e3)))
    return (hx, hy), fr, sig


def halfplanes(features, sides=()) -> list[tuple[np.ndarray, float]]:
    """``(normal, offset)`` pairs, ``normal . H >= offset``, of the H allowed by the features: strips
    of the edges and, for vertex k with side ``sides[k]`` (+1 ahead, -1 behind), its (reflected) cone."""
    out, sides = [], list(sides)
    for f in features:
        if f.kind == "E":
            ee, base = float(f.e @ f.e), float(f.e @ f.a)
            out += [(f.e, base + f.lo * ee), (-f.e, -(base + f.hi * ee))]
        else:
            s = sides.pop(0)
            # s * cross(H - V, nb) >= 0 and s * cross(na, H - V) >= 0
            nb, na, v = f.nb, f.na, f.a
            out += [(s * np.array([nb[1], -nb[0]]), s * float(v[0] * nb[1] - v[1] * nb[0])),
                    (s * np.array([-na[1], na[0]]), s * float(na[0] * v[1] - na[1] * v[0]))]
    return out


def region(features, sides=(), box: float = 50.0) -> list:
    """Vertices of the convex set of admissible H for one side pattern (empty list: none)."""
    poly = [np.array(v, dtype=float) for v in ((-box, -box), (box, -box), (box, box), (-box, box))]
    for normal, offset in halfplanes(features, sides):
        poly = clip_halfplane(poly, np.asarray(normal, dtype=float), offset)
        if len(poly) < 3:
            return []
    return poly


def strip_region(features, box: float = 50.0) -> list:
    """Vertices of the set of H projecting onto all three edges (empty list: no grip)."""
    return region(features, (), box)


def _quad(y):
    """Coefficients ``(c2, c1, c0)`` of the quadratics through (0, y0), (1/2, yh), (1, y1) (last axis)."""
    y0, yh, y1 = y[..., 0], y[..., 1], y[..., 2]
    return np.stack([2 * (y0 - 2 * yh + y1), -3 * y0 + 4 * yh - y1, y0], axis=-1)


def _roots01(c: np.ndarray) -> np.ndarray:
    """All real roots in [0, 1] of the quadratics ``c`` (shape (..., 3)), flattened."""
    a, b, k = (c[..., i].ravel() for i in range(3))
    scale = np.maximum(np.abs(c).reshape(-1, 3).max(axis=1), 1e-300)
    lin = np.abs(a) <= 1e-12 * scale
    disc = b * b - 4 * a * k
    with np.errstate(divide="ignore", invalid="ignore"):
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        r = np.concatenate([np.where(lin, -k / b, (-b + sq) / (2 * a)),
                            np.where(lin, np.nan, (-b - sq) / (2 * a))])
    return r[np.isfinite(r) & (r >= -1e-12) & (r <= 1 + 1e-12)]


def _det3(P, G=None):
    """Signed doubled areas of the triangles ``P`` (..., 3, 2); with ``G``, one per replaced vertex."""
    def area(p, q, r):
        pq, pr = q - p, r - p
        return pq[..., 0] * pr[..., 1] - pq[..., 1] * pr[..., 0]
    p1, p2, p3 = P[..., 0, :], P[..., 1, :], P[..., 2, :]
    if G is None:
        return area(p1, p2, p3)
    g = np.broadcast_to(np.asarray(G, dtype=float), p1.shape)
    return np.stack([area(g, p2, p3), area(p1, g, p3), area(p1, p2, g)], axis=-1)


def _boundary_candidates(features, region, sigma, G) -> np.ndarray:
    """Candidate H on every side of the strip region: ends, piece crossings, piece stationary points."""
    R = np.array(region)
    P0, P1 = R, np.roll(R, -1, axis=0)
    Hs = P0[:, None, :] + np.array([0.0, 0.5, 1.0])[None, :, None] * (P1 - P0)[:, None, :]   # (S, 3, 2)
    P = np.empty(Hs.shape[:2] + (3, 2))
    for k, f in enumerate(features):
        fr = (Hs - f.a) @ f.e / float(f.e @ f.e)
        P[:, :, k] = f.a + fr[..., None] * f.e
    D = _quad(_det3(P))                                  # (S, 3)
    N = _quad(np.moveaxis(_det3(P, G), -1, 1))           # (S, 3 pieces, 3 coefs)
    polys = []
    for j in range(3):
        for k in range(j + 1, 3):
            polys += [sigma[j] * N[:, k] - sigma[k] * N[:, j], sigma[j] * N[:, k] + sigma[k] * N[:, j]]
        d2, d1, d0 = D[:, 0], D[:, 1], D[:, 2]
        n2, n1, n0 = N[:, j, 0], N[:, j, 1], N[:, j, 2]
        polys.append(np.stack([d2 * n1 - d1 * n2, 2 * (d2 * n0 - d0 * n2), d1 * n0 - d0 * n1], axis=-1))
    ts = [_roots01(np.stack(polys, axis=1)[s]) for s in range(len(R))]
    pts = [P0[s] + t[:, None] * (P1[s] - P0[s]) for s, t in enumerate(ts)]
    return np.vstack([R] + pts)


def edge_triple(features, G=(0.0, 0.0)) -> Analytic:
    """Optimum of an edge triple: the closed form, else the boundary enumeration."""
    cf = edge_closed_form(features, G)
    if cf is None:
        return Analytic(0.0, "direction-test")
    H, fr, sig = cf
    sigma = np.array(sig)
    if all(f.lo - TOL <= x <= f.hi + TOL for f, x in zip(features, fr)):
        return Analytic(1.0, "closed-form", np.array(H), fr, sigma)
    region = strip_region(features)
    if not region:
        return Analytic(0.0, "empty-region", sigma=sigma)
    cands = _boundary_candidates(features, region, sigma, G)
    Q, *_ = triple_quality(features, cands, G)
    best = int(np.argmax(Q))
    Hb = np.array(cands[best])
    frs = tuple(float((Hb - f.a) @ f.e / (f.e @ f.e)) for f in features)
    return Analytic(float(Q[best]), "closed-form+boundary-enumeration", Hb, frs, sigma,
                    {"closed_form_H": list(H), "candidates": len(cands)})


# --- anti-parallel pairs ---------------------------------------------------------------------------
def _ratio(num: float, den: float) -> float:
    if den > 0:
        return num / den
    return np.inf if num > 0 else 0.0


def antiparallel(one, two, G=(0.0, 0.0)) -> Analytic:
    """Finger 1 on edge ``one``, fingers 2 and 3 on edge ``two`` (anti-parallel), exact optimum."""
    G = np.asarray(G, dtype=float)
    u = two.e / np.linalg.norm(two.e)
    nb = two.n
    a = float(nb @ (G - one.a))      # signed distance of G from line a, measured towards line b
    b = float(nb @ (two.a - G))      # and from G to line b
    lam1, L = b / (a + b), a / (a + b)
    C1 = 0.5 / abs(lam1) if lam1 != 0 else np.inf
    bound = abs(a + b) / (2 * max(abs(a), abs(b)))
    sa = sorted(float(u @ (one.a + x * one.e - G)) for x in (one.lo, one.hi))
    sb_lo, sb_hi = (float(u @ (two.a + x * two.e - G)) for x in (two.lo, two.hi))
    lo1, hi1 = max(sa[0], sb_lo), min(sa[1], sb_hi)
    if lo1 > hi1 + TOL or sb_hi - sb_lo <= TOL:
        return Analytic(0.0, "empty-region", details={"bound": bound})

    def pole_in(s1, lo, hi):  # does finger 2's (3's) vertical load vanish somewhere in [lo, hi]?
        if abs(L) < 1e-15:
            return abs(lam1 * s1) < 1e-15
        z = -lam1 * s1 / L
        return lo <= z <= hi

    def best(s1):
        # the pole at s1 itself is removable (0/0: finger 1 at G's projection); exclude a tolerance
        gap = max(TOL, 1e-9 * (sb_hi - sb_lo))
        r2 = np.inf if pole_in(s1, s1 + gap, sb_hi) else _ratio(sb_hi - s1, 2 * abs(L * sb_hi + lam1 * s1))
        r3 = np.inf if pole_in(s1, sb_lo, s1 - gap) else _ratio(s1 - sb_lo, 2 * abs(L * sb_lo + lam1 * s1))
        return min(C1, r2, r3), r2, r3

    cands = [lo1, hi1, 0.0]
    if abs(lam1) > 1e-15:
        cands += [-L * sb_hi / lam1, -L * sb_lo / lam1]
    for sg in (1, -1):  # R2 = R3 (quadratic), R2 = C1 and R3 = C1 (linear), with both signs of |.|
        q = np.polysub(np.polymul([-1, sb_hi], [lam1, L * sb_lo]), sg * np.polymul([1, -sb_lo], [lam1, L * sb_hi]))
        cands += [float(r.real) for r in np.roots(np.trim_zeros(q, "f") if np.any(q) else [1])
                  if abs(r.imag) < 1e-12]
        if np.isfinite(C1):
            for end, sign_s in ((sb_hi, -1), (sb_lo, 1)):  # (±(end - s1)) = 2 C1 sg (L end + lam1 s1)
                den = sign_s - 2 * C1 * sg * lam1
                if abs(den) > 1e-15:
                    cands.append((2 * C1 * sg * L * end + sign_s * end) / den)
    cands = [min(max(c, lo1), hi1) for c in cands if np.isfinite(c)]
    vals = [best(c)[0] for c in cands]
    k = int(np.argmax(vals))
    s1 = cands[k]
    _, r2, r3 = best(s1)
    s3 = -lam1 * s1 / L if (np.isinf(r2) and abs(L) > 1e-15 and s1 < sb_hi) else sb_hi
    s2 = -lam1 * s1 / L if (np.isinf(r3) and abs(L) > 1e-15 and s1 > sb_lo) else sb_lo
    frac = (float((s1 + u @ G - u @ one.a) / (u @ one.e)), float((s2 + u @ G - u @ two.a) / (u @ two.e)),
            float((s3 + u @ G - u @ two.a) / (u @ two.e)))
    Q = float(vals[k])
    attained = Q >= bound * (1 - 1e-12)
    method = "antiparallel-closed-form" if attained else "antiparallel-closed-form+boundary-enumeration"
    return Analytic(Q, method, fractions=frac, details={"bound": bound, "a": abs(a), "b": abs(b)})


# --- anti-parallel grips at given fractions --------------------------------------------------------
def pair_quality(one, two, fractions, G=(0.0, 0.0), tol: float = TOL):
    """``(Q, sigma, lam, P)`` of finger 1 on ``one`` and fingers 2, 3 on ``two`` at ``fractions``.

    The lever rule gives the shares: along the edges, finger 1 must lie between fingers 2 and 3.
    """
    x1, x2, x3 = fractions
    P = np.array([one.a + x1 * one.e, two.a + x2 * two.e, two.a + x3 * two.e])
    u = two.e / np.linalg.norm(two.e)
    s = P @ u
    S = np.array([s[2] - s[1], s[2] - s[0], s[0] - s[1]])
    ok = (S[1] >= -tol) and (S[2] >= -tol) and S[0] > tol
    ok = ok and all(f.lo - tol <= x <= f.hi + tol for f, x in ((one, x1), (two, x2), (two, x3)))
    sigma = np.clip(S, 0.0, None) / max(S[0] * 2, 1e-300)
    lam, _ = barycentric(P[None], G)
    Q = float(quality(sigma, lam[0])) if ok else 0.0
    return Q, sigma, lam[0], P
