"""Vectorised bounds of the prehension search (docs/theory.md §2): closed forms over all edge triples at once,
certified lower bounds on the force of every candidate, and proofs that a candidate has no grip.

Everything here is numpy over arrays of candidates, in the local frame of :mod:`geometry` (G at the
origin, lengths divided by the part's diameter), so the numbers do not depend on where the part is or
how large it is.  Forces are in units of ``W / mu``.

Bounds used (all theorems, hence certificates):

* ``Q <= 1`` for every grip, so ``total >= 1`` (units ``W / mu``), with equality iff ``lambda = sigma``;
* ``max = max(sigma) / Q >= max(sigma)``; for an edge triple ``sigma`` is fixed by the normals;
* every finger carries ``|w_i| = W |lambda_i| <= mu F_i``: ``total >= sum |lambda_i|`` and
  ``max >= max |lambda_i|`` — exact numbers when the contacts are fixed (three vertices);
* ``max >= 1/3`` (the largest of three shares summing to one), and for two fixed edge normals
  ``max >= c / (1 + c)``, ``c = cos(gamma / 2)`` (:func:`two_normal_share_bound`).
* an edge triple whose ``H*`` misses its edges: ``total >= (1 + r) W/mu`` with ``r`` from the distance
  of ``H*`` to the strips (:func:`off_strip_excess`, proof there); strips with no common point are a
  proof of no grip (:func:`empty_strips`).  Triples with reflex vertices: :mod:`arc_bounds`.

A candidate has no grip when its directions lie in one closed half-plane (:func:`halfplane_proof`):
then no choice of them can positively span the plane.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.prehension.geometry import clip_halfplane

#: Sign tolerance of unit-normal cross products (dimensionless: the normals are unit vectors).
SPAN_TOL = 1e-9
#: Fraction tolerance of the closed form landing on its edges (fractions are dimensionless).
FRACTION_TOL = 1e-9


def index_triples(n: int) -> np.ndarray:
    """All ``i < j < k`` below ``n`` as an ``(C(n, 3), 3)`` array, built row block by row block."""
    blocks = []
    for i in range(n - 2):
        j, k = np.triu_indices(n - i - 1, 1)
        blocks.append(np.c_[np.full(len(j), i), j + i + 1, k + i + 1])
    return np.vstack(blocks) if blocks else np.zeros((0, 3), dtype=int)


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


@dataclass(frozen=True)
class EdgeTriples:
    """Closed form of every edge triple: spanning mask, shares, ``H*``, and whether ``H*`` lands."""

    idx: np.ndarray        # (M, 3) edge positions in the features list
    spans: np.ndarray      # normals positively span (else: no grip, a proof)
    sigma: np.ndarray      # (M, 3) Lami shares
    H: np.ndarray          # (M, 2) closed-form H* (meaningful where spans)
    fractions: np.ndarray  # (M, 3) edge fractions of H*'s projections
    lands: np.ndarray      # H* projects onto all three edges: the optimum, total = W/mu exactly
    excess: np.ndarray | None = None  # (M,) certified lower bound of total / (W/mu) - 1 (off_strip_excess)
    empty: np.ndarray | None = None   # (M,) the three strips have no common point: no grip (empty_strips)

    def lower_bound(self, objective: str) -> np.ndarray:
        """Certified lower bound on the force (units ``W/mu``); exact where ``lands``; inf: no grip.

        ``total >= (1 + excess) W/mu`` and ``max = max(sigma) total`` (:func:`off_strip_excess`).
        """
        tau = 1.0 + (np.zeros(len(self.idx)) if self.excess is None else np.nan_to_num(self.excess))
        lb = tau if objective == "total" else self.sigma.max(axis=1) * tau
        if self.empty is not None:
            lb = np.where(self.empty, np.inf, lb)
        return np.where(self.spans, lb, np.inf)


def edge_triples(E: EdgeArrays, idx: np.ndarray, sharpen: bool = True) -> EdgeTriples:
    """The closed form ``H* = M^-1 (G - sum sigma_i n_i n_i^T a_i)`` (docs/theory.md §2) over all triples.

    Only the triples whose normals span are carried through the closed form (plain array arithmetic,
    no einsum: this runs over ~1.3 million triples of a 200-gon).  With ``sharpen`` the triples whose
    ``H*`` does not land also get :func:`empty_strips` and :func:`off_strip_excess` (without, their
    bound is the theorem ``Q <= 1`` alone, enough when some triple lands and the objective is total).
    """
    M = len(idx)
    n = E.n
    i, j, k = idx[:, 0], idx[:, 1], idx[:, 2]
    C = np.outer(n[:, 0], n[:, 1]) - np.outer(n[:, 1], n[:, 0])   # C[p, q] = cross(n_p, n_q)
    c1, c2, c3 = C[j, k], C[k, i], C[i, j]
    spans = ((c1 > SPAN_TOL) & (c2 > SPAN_TOL) & (c3 > SPAN_TOL)) | (
        (c1 < -SPAN_TOL) & (c2 < -SPAN_TOL) & (c3 < -SPAN_TOL))
    sigma = np.full((M, 3), np.nan)
    H = np.full((M, 2), np.nan)
    fr = np.full((M, 3), np.nan)
    sel = np.flatnonzero(spans)
    s = np.abs(np.c_[c1[sel], c2[sel], c3[sel]])
    sg = s / s.sum(axis=1, keepdims=True)
    sigma[sel] = sg
    ii = idx[sel]
    nx, ny = n[ii, 0], n[ii, 1]                       # (S, 3)
    m00 = (sg * ny * ny).sum(axis=1)                  # u = (-ny, nx)
    m01 = (-sg * ny * nx).sum(axis=1)
    m11 = (sg * nx * nx).sum(axis=1)
    na = nx * E.a[ii, 0] + ny * E.a[ii, 1]
    r0 = -(sg * nx * na).sum(axis=1)
    r1 = -(sg * ny * na).sum(axis=1)
    det = m00 * m11 - m01 * m01
    hx, hy = (m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
    ex, ey = E.e[ii, 0], E.e[ii, 1]
    f = ((hx[:, None] - E.a[ii, 0]) * ex + (hy[:, None] - E.a[ii, 1]) * ey) / (ex * ex + ey * ey)
    H[sel] = np.c_[hx, hy]
    fr[sel] = f
    lands = np.zeros(M, dtype=bool)
    lands[sel] = np.isfinite(f).all(axis=1) & (f >= E.lo[ii] - FRACTION_TOL).all(axis=1) & (
        f <= E.hi[ii] + FRACTION_TOL).all(axis=1)
    base = EdgeTriples(idx, spans, sigma, H, fr, lands, np.zeros(M), np.zeros(M, dtype=bool))
    return sharpened(E, base) if sharpen else base


def sharpened(E: EdgeArrays, et: EdgeTriples) -> EdgeTriples:
    """``et`` with :func:`empty_strips` and :func:`off_strip_excess` for the triples that span and whose
    ``H*`` does not land."""
    off = np.flatnonzero(et.spans & ~et.lands)
    empty = np.zeros(len(et.idx), dtype=bool)
    excess = np.zeros(len(et.idx))
    empty[off] = empty_strips(E, et.idx[off])
    off = off[~empty[off]]          # the bound of the others (empty ones have none: no grip)
    if len(off):
        sg = et.sigma[off]
        nx, ny = E.n[et.idx[off], 0], E.n[et.idx[off], 1]
        M = ((sg * ny * ny).sum(axis=1), (-sg * ny * nx).sum(axis=1), (sg * nx * nx).sum(axis=1))
        excess[off] = off_strip_excess(E, et.idx[off], sg, M, et.fractions[off], pair_diameters(E))
    return replace(et, excess=excess, empty=empty)


def empty_strips(E: EdgeArrays, idx: np.ndarray, first: int = 0) -> np.ndarray:
    """True where no H projects onto all three edges (admissible parts): a proof of no grip.

    The strips of two non-parallel edges (``first`` and the next, cyclically) meet in a parallelogram
    whose corners solve ``e_p . (H - a_p) = f_p |e_p|^2`` for ``f_p`` in ``{lo_p, hi_p}``; the third
    edge's fraction is affine in H, so its range over the parallelogram is the range at the corners,
    and the strips meet iff that range meets ``[lo, hi]`` (relative tolerance ``FRACTION_TOL``).
    Edges whose normals span the plane are pairwise non-parallel.
    """
    p, q, r = idx[:, first % 3], idx[:, (first + 1) % 3], idx[:, (first + 2) % 3]
    ep, eq, er = E.e[p], E.e[q], E.e[r]
    det = ep[:, 0] * eq[:, 1] - ep[:, 1] * eq[:, 0]
    bp0 = (ep * E.a[p]).sum(axis=1)
    bq0 = (eq * E.a[q]).sum(axis=1)
    ee_p, ee_q, ee_r = (ep * ep).sum(axis=1), (eq * eq).sum(axis=1), (er * er).sum(axis=1)
    fmin, fmax = np.full(len(idx), np.inf), np.full(len(idx), -np.inf)
    for fp in (E.lo[p], E.hi[p]):
        for fq in (E.lo[q], E.hi[q]):
            bp, bq = bp0 + fp * ee_p, bq0 + fq * ee_q        # ep . H = bp, eq . H = bq
            hx, hy = (bp * eq[:, 1] - bq * ep[:, 1]) / det, (ep[:, 0] * bq - eq[:, 0] * bp) / det
            f = ((hx - E.a[r, 0]) * er[:, 0] + (hy - E.a[r, 1]) * er[:, 1]) / ee_r
            fmin, fmax = np.minimum(fmin, f), np.maximum(fmax, f)
    with np.errstate(invalid="ignore"):
        return (fmax < E.lo[r] - FRACTION_TOL) | (fmin > E.hi[r] + FRACTION_TOL)


def pair_diameters(E: EdgeArrays) -> np.ndarray:
    """``(n, n)`` largest distance between a point of the admissible part of edge p and one of edge q
    (the largest distance between two segments is between two of their end points)."""
    ends = np.stack([E.a + E.lo[:, None] * E.e, E.a + E.hi[:, None] * E.e], axis=1)   # (n, 2, 2)
    d = np.linalg.norm(ends[:, None, :, None, :] - ends[None, :, None, :, :], axis=-1)  # (n, n, 2, 2)
    return d.max(axis=(2, 3))


def off_strip_excess(E: EdgeArrays, idx: np.ndarray, sigma: np.ndarray, M, fractions: np.ndarray,
                     pair_diam: np.ndarray) -> np.ndarray:
    """Certified lower bound ``r`` of ``total / (W/mu) - 1`` for edge triples whose ``H*`` does not land.

    **Theorem.** Let ``tau(H) = 1/Q(H)`` (total force in units ``W/mu``) at an admissible ``H``, ``sigma``
    the shares, ``P_i(H) = a_i + u_i u_i^T (H - a_i)`` the contacts, ``M = sum sigma_i u_i u_i^T`` and
    ``D`` the largest distance between contacts (at most the largest distance between the admissible
    parts of two of the edges, :func:`pair_diameters`).  Then, with ``sigma_min`` the smallest share,

        ``tau(H) >= 1 + |M (H - H*)| / ((1 - sigma_min) D)``.

    *Proof.* ``|lam_i| <= tau sigma_i`` by definition of ``Q``; with ``sum lam = sum sigma = 1`` the
    differences ``c = lam - sigma`` satisfy ``c_i <= (tau - 1) sigma_i`` and
    ``c_i = 1 - sum_{j != i} lam_j - sigma_i >= -(tau - 1)(1 - sigma_i)``, and ``sum c = 0``.  Let
    ``s = sum_{c_i > 0} c_i = sum_{c_i < 0} |c_i|``; at most two ``c_i`` are positive (else ``s = 0``), so
    ``s <= (tau - 1)(1 - sigma_min)``.  G (the origin) ``= sum lam_i P_i``, hence
    ``sum sigma_i P_i(H) = -sum c_i P_i = -s (Pbar+ - Pbar-)`` with ``Pbar+-`` convex combinations of
    contacts, of norm at most ``s D``.  The left side is affine in H with derivative ``M`` and vanishes at
    ``H*`` (that is the closed form), so ``|M (H - H*)| <= s D`` and the claim follows.

    Over the admissible set S (three strips), ``min_S |M (H - H*)| >= max_i rho_i`` with ``rho_i`` the
    minimum over strip i alone: if ``H*``'s fraction on edge i misses ``[lo_i, hi_i]`` by ``g_i`` (in
    fractions), every ``v = H - H*`` of the strip has ``|e_i . v| >= g_i |e_i|^2``, and the least
    ``|M v|`` under ``|w . v| >= g`` is ``g / |M^-1 w|`` (put ``y = M v``: ``|w . M^-1 y| <= |M^-1 w| |y|``).
    So ``r = max_i rho_i / ((1 - sigma_min) D)`` bounds ``tau - 1`` from below on all of S; for the
    objective ``max = max(sigma) tau``.  The result is shrunk by a relative 1e-9 against rounding.
    """
    m00, m01, m11 = M
    det = m00 * m11 - m01 * m01
    i, j, k = idx[:, 0], idx[:, 1], idx[:, 2]
    rho = np.zeros(len(idx))
    for col in range(3):
        p = idx[:, col]
        ex, ey = E.e[p, 0], E.e[p, 1]
        ee = ex * ex + ey * ey
        miss = np.maximum(np.maximum(E.lo[p] - fractions[:, col], fractions[:, col] - E.hi[p]), 0.0)
        wx, wy = (m11 * ex - m01 * ey) / det, (m00 * ey - m01 * ex) / det      # M^-1 e
        rho = np.maximum(rho, miss * ee / np.hypot(wx, wy))
    D = np.maximum(np.maximum(pair_diam[i, j], pair_diam[j, k]), pair_diam[i, k])
    with np.errstate(divide="ignore", invalid="ignore"):
        r = rho / ((1.0 - sigma.min(axis=1)) * D)
    return np.where(np.isfinite(r), r * (1 - 1e-9), 0.0)


def anti_parallel(edges, tol: float = 1e-9) -> list[tuple[int, int]]:
    """Pairs of edge *indices* ``(i, j)``, ``i < j``, whose inward normals are opposite (vectorised:
    the polygon's own double loop is quadratic in Python)."""
    if len(edges) < 2:
        return []
    n = np.array([f.n for f in edges])
    known = np.array([f.tol for f in edges])  # the input's rounding, far from the origin
    cross = n[:, None, 0] * n[None, :, 1] - n[:, None, 1] * n[None, :, 0]
    dot = n @ n.T
    within = np.maximum(tol, known[:, None] + known[None, :])
    a, b = np.nonzero(np.triu((np.abs(cross) <= within) & (dot < 0), 1))
    return [(edges[p].index, edges[q].index) for p, q in zip(a, b)]


def shares_by_solve(normals: np.ndarray) -> np.ndarray:
    """Lami shares by another route: solve ``[n1 n2] x = -n3`` (then ``sigma ~ (x1, x2, 1)``).

    Used by the search's check to re-derive, independently of the cross products of
    :func:`edge_triples`, the bounds that pruned candidates.  ``normals`` has shape ``(M, 3, 2)``; rows
    whose normals do not positively span are nan.
    """
    A = np.stack([normals[:, 0], normals[:, 1]], axis=2)          # columns n1, n2
    det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] * A[:, 1, 0]
    ok = np.abs(det) > 1e-12
    A = np.where(ok[:, None, None], A, np.eye(2))                 # singular rows: solved, then dropped
    x = np.where(ok[:, None], np.linalg.solve(A, -normals[:, 2][..., None])[..., 0], np.nan)
    v = np.c_[x, np.ones(len(normals))]
    good = ok & (x > SPAN_TOL).all(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(good[:, None], v / v.sum(axis=1, keepdims=True), np.nan)


# --- directions of any feature triple ---------------------------------------------------------------
def direction_arcs(features) -> list[tuple[float, float]]:
    """Each feature's admissible force directions as an angle arc ``(start, width)``, width in [0, pi)."""
    out = []
    for f in features:
        if f.kind == "E":
            out.append((float(np.arctan2(f.n[1], f.n[0])), 0.0))
        else:
            a0 = float(np.arctan2(f.na[1], f.na[0]))
            w = float(np.arctan2(_cross(f.na, f.nb), f.na @ f.nb))  # cross(na, nb) > 0: counter-clockwise
            out.append((a0, w))
    return out


def halfplane_proof(features, floor_only: bool = False) -> bool:
    """True when every admissible direction lies in one closed half-plane: no grip can exist.

    The arcs lie in one closed half-circle iff, for some arc k, every arc lifted to start in
    ``[s_k, s_k + 2 pi)`` ends by ``s_k + pi`` (a half-circle containing them can start at an arc's start).
    """
    arcs = [(s % (2 * np.pi), w) for s, w in direction_arcs(features)]
    # two arcs' ends, each known only to f.tol; ``floor_only``: the proof without the input's rounding
    tol = SPAN_TOL if floor_only else max([SPAN_TOL] + [2.0 * f.tol for f in features])
    for sk, _ in arcs:
        reach = max((sj - sk) % (2 * np.pi) + wj for sj, wj in arcs)
        if reach <= np.pi + tol:
            return True
    return False


def fixed_contact_bound(features, objective: str) -> float:
    """Lower bound (units ``W/mu``) for three vertex contacts: ``sum |lambda|`` or ``max |lambda|``."""
    P = np.array([f.a for f in features])
    A = _cross(P[1] - P[0], P[2] - P[0])
    if abs(A) <= 1e-12 * max(1.0, float(np.abs(P).max()) ** 2):
        return np.inf  # collinear contacts: lambda does not exist, no grip
    lam = np.array([_cross(P[1], P[2]), _cross(P[2], P[0]), _cross(P[0], P[1])]) / A
    return float(np.abs(lam).sum()) if objective == "total" else float(max(np.abs(lam).max(), np.abs(lam).sum() / 3))


def two_normal_share_bound(n1, n2) -> float:
    """Lower bound on the largest share when two directions are the fixed normals ``n1, n2``.

    With gamma the angle between them, the third direction splits ``2 pi - gamma`` into alpha + beta,
    and ``sigma_3 = sin(gamma) / (sin(gamma) + sin(alpha) + sin(beta)) >= c / (1 + c)``, ``c = cos(gamma/2)``
    (``sin(alpha) + sin(beta) <= 2 sin(gamma / 2)`` by concavity).
    """
    gamma = float(np.arccos(np.clip(n1 @ n2, -1.0, 1.0)))
    c = np.cos(gamma / 2)
    return float(c / (1 + c))


def vertex_lower_bound(features, objective: str) -> float:
    """Certified lower bound on the force of a triple with a reflex vertex (units ``W/mu``)."""
    if all(f.kind == "V" for f in features):
        return fixed_contact_bound(features, objective)
    if objective == "total":
        return 1.0
    edges = [f for f in features if f.kind == "E"]
    if len(edges) == 2:
        return max(1.0 / 3.0, two_normal_share_bound(edges[0].n, edges[1].n))
    return 1.0 / 3.0


def _affine_direction(f, side):
    """A finger's unnormalised force direction as ``alpha * H + b`` (edge: ``0, n``; vertex: ``s, -s V``)."""
    if f.kind == "E":
        return 0.0, np.asarray(f.n, dtype=float)
    return float(side), -float(side) * np.asarray(f.a, dtype=float)


def spanning_halfplanes(features, sides, o: float):
    """The spanning conditions ``o * cross(d_j, d_k) >= 0`` as half-planes in H, or None if a constant
    one fails.  Every cross product is affine in H (the ``H x H`` term vanishes)."""
    sides = iter(sides)
    dirs = [_affine_direction(f, next(sides) if f.kind == "V" else 0) for f in features]
    out = []
    for i in range(3):
        (al, b), (be, c) = dirs[(i + 1) % 3], dirs[(i + 2) % 3]
        w = al * c - be * b
        normal, const = np.array([w[1], -w[0]]), float(_cross(b, c))
        if not np.any(normal):
            if o * const <= SPAN_TOL:
                return None
            continue
        out.append((o * normal, -o * const))
    return out


def _area(poly) -> float:
    P = np.array(poly)
    return 0.5 * abs(float(_cross(P, np.roll(P, -1, axis=0)).sum()))


def region_proof(features, halfplanes_of) -> bool:
    """True when, for every side pattern and orientation, the admissible and spanning H form an empty
    (or zero-area) set, clipped to boxes of half-width 2, 1e4 and 1e8 part diameters (the area test is
    relative to each box; grips with H beyond 1e8 diameters are not considered).
    ``halfplanes_of(features, sides)`` gives the admissibility half-planes."""
    from itertools import product

    nv = sum(f.kind == "V" for f in features)
    for sides in product((1.0, -1.0), repeat=nv):
        base = halfplanes_of(features, sides)
        for o in (1.0, -1.0):
            span = spanning_halfplanes(features, sides, o)
            if span is None:
                continue
            for box in (2.0, 1e4, 1e8):
                poly = [np.array(v, dtype=float) for v in ((-box, -box), (box, -box), (box, box), (-box, box))]
                for normal, offset in list(base) + span:
                    scale = float(np.linalg.norm(normal))
                    if scale == 0:
                        continue
                    poly = clip_halfplane(poly, np.asarray(normal, dtype=float) / scale, offset / scale)
                    if len(poly) < 3:
                        break
                if len(poly) >= 3 and _area(poly) > 1e-14 * box * box:
                    return False
    return True
