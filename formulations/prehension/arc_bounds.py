"""Certified lower bounds, vectorised over many triples, for prehension triples with reflex vertices.

A reflex vertex's force direction is not fixed but it always lies in the vertex's normal cone
(docs/theory.md §2: whichever of ``+-(H - V)`` lies in the cone), an arc of angles ``[theta_a, theta_a + w]`` with
``w < pi``; an edge's direction is its normal (an arc of width 0).  The shares ``sigma`` depend on the
directions only, so bounds over the product of the arcs hold for every admissible grip.

Each vertex arc is cut into ``K`` cells.  On a cell every angle lies in an interval, so every
``Delta_i = theta_k - theta_j`` (``(i, j, k)`` cyclic) does too, and ``sin`` over an interval is known
exactly (the end values, and ``+-1`` where the interval holds ``+-pi/2 + 2 pi m``).  For the
orientation ``o = +-1`` the cross products ``s_i = o sin(Delta_i)`` must all be positive (the
directions positively span the plane), so a cell where some ``o sin(Delta_i)`` is nowhere positive
holds no grip of that orientation.  Otherwise ``s_i in [s_lo_i, s_hi_i]`` and, since
``sigma_i = s_i / (s_i + sum_{j != i} s_j)`` increases with ``s_i`` and decreases with the others,

* ``max(sigma) >= max_i s_lo_i / (s_lo_i + sum_{j != i} s_hi_j)`` and ``max(sigma) >= 1/3``;
* ``sigma_i <= s_hi_i / (s_hi_i + sum_{j != i} s_lo_j)``.

Forces (units ``W / mu``): ``total = 1/Q = max_i |lam_i| / sigma_i``, ``max = max(sigma) total``.  Always
``total >= 1`` (``Q <= 1``).  With three vertices the contacts, hence ``lam``, are fixed and
``total >= max(sum |lam_i|, max_i |lam_i| / sigma_hi_i)``, ``max >= max |lam_i|`` (since
``max(sigma) / sigma_i >= 1``).  The bound of a triple is the least over its cells and orientations of
``total_lb`` or ``max(sigma)_lb * total_lb``: every admissible grip lies in some cell, so it is a
certificate.  Infinity means that no cell admits spanning directions (no grip at all).
"""
from __future__ import annotations

from itertools import product

import numpy as np

TWO_PI = 2 * np.pi


def feature_arcs(features) -> tuple[np.ndarray, np.ndarray]:
    """``(start, width)`` of each feature's direction arc (width 0 for an edge)."""
    th = np.empty(len(features))
    w = np.zeros(len(features))
    for k, f in enumerate(features):
        if f.kind == "E":
            th[k] = np.arctan2(f.n[1], f.n[0])
        else:
            th[k] = np.arctan2(f.na[1], f.na[0])
            w[k] = np.arctan2(f.na[0] * f.nb[1] - f.na[1] * f.nb[0], f.na @ f.nb)
    return th, w


def _contains(lo, hi, x):
    """Whether ``[lo, hi]`` holds some ``x + 2 pi m``."""
    return np.ceil((lo - x) / TWO_PI) <= np.floor((hi - x) / TWO_PI)


def sin_range(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact ``(min, max)`` of ``sin`` over the intervals ``[lo, hi]``."""
    a, b = np.sin(lo), np.sin(hi)
    smin, smax = np.minimum(a, b), np.maximum(a, b)
    smax = np.where(_contains(lo, hi, np.pi / 2), 1.0, smax)
    smin = np.where(_contains(lo, hi, -np.pi / 2), -1.0, smin)
    return smin, smax


def cell_bounds(lo: np.ndarray, hi: np.ndarray, lam_lo: np.ndarray | None, objective: str) -> np.ndarray:
    """Lower bound of the force on each cell: ``lo``, ``hi`` of shape (..., 3) bound the three angles;
    ``lam_lo`` (..., 3) lower bounds of ``|lam_i|`` over the cell (or None: only ``total >= 1``)."""
    best = np.full(lo.shape[:-1], np.inf)
    dlo = np.stack([lo[..., (i + 2) % 3] - hi[..., (i + 1) % 3] for i in range(3)], axis=-1)
    dhi = np.stack([hi[..., (i + 2) % 3] - lo[..., (i + 1) % 3] for i in range(3)], axis=-1)
    smin, smax = sin_range(dlo, dhi)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for o in (1.0, -1.0):
            s_lo = np.maximum(0.0, smin if o > 0 else -smax)
            s_hi = smax if o > 0 else -smin
            ok = (s_hi > 0).all(axis=-1)
            tot_hi, tot_lo = s_hi.sum(axis=-1, keepdims=True), s_lo.sum(axis=-1, keepdims=True)
            sig_lo = s_lo / (s_lo + tot_hi - s_hi)
            sig_hi = s_hi / (s_hi + tot_lo - s_lo)
            smax_lb = np.maximum(np.nan_to_num(sig_lo, nan=0.0).max(axis=-1), 1.0 / 3.0)
            tau = np.ones(lo.shape[:-1])
            if lam_lo is not None:
                tau = np.maximum(np.maximum(tau, lam_lo.sum(axis=-1)),
                                 np.nan_to_num(lam_lo / sig_hi, nan=0.0).max(axis=-1))
            lb = tau if objective == "total" else smax_lb * tau
            if lam_lo is not None and objective == "max":
                lb = np.maximum(lb, lam_lo.max(axis=-1))
            best = np.minimum(best, np.where(ok, lb, np.inf))
    return best


def lam_lower(P: np.ndarray) -> np.ndarray:
    """Lower bounds of ``|lam_i|`` (G at the origin) over cells given by the corners ``P`` of shape
    (..., corners, 3, 2): every ``N_i = cross(P_j, P_k)`` and ``D = sum N`` is affine in each edge
    fraction, so over a box of fractions its extremes are at the corners, and
    ``|lam_i| = |N_i| / |D| >= min |N_i| / max |D|`` (whatever the sign of D).  Where ``N_i`` changes
    sign the bound is 0."""
    def cr(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    N = np.stack([cr(P[..., (i + 1) % 3, :], P[..., (i + 2) % 3, :]) for i in range(3)], axis=-1)
    D = N.sum(axis=-1)                                   # (..., corners)
    n_ok = (N > 0).all(axis=-2) | (N < 0).all(axis=-2)   # (..., 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.abs(N).min(axis=-2) / np.abs(D).max(axis=-1)[..., None]
    return np.where(n_ok, np.nan_to_num(out, nan=0.0, posinf=0.0), 0.0)


def _arc_overlap(x0, Lx, y0, Ly):
    """Overlap ``[start, end]`` (relative to ``x0``) of the arcs ``[x0, x0 + Lx]`` and ``[y0, y0 + Ly]``,
    both narrower than pi (so it is one arc or empty: ``start > end``)."""
    d = np.mod(y0 - x0, TWO_PI)
    lead = (d <= Lx)                                    # Y starts inside X
    wrap = (d + Ly >= TWO_PI)                           # Y starts before X and reaches into it
    start = np.where(lead, d, np.where(wrap, 0.0, np.inf))
    end = np.where(lead, np.minimum(d + Ly, Lx), np.where(wrap, np.minimum(d + Ly - TWO_PI, Lx), -np.inf))
    return start, end


def _couple_vertex(lo, hi, P, V, n):
    """Narrow a vertex's direction cell with the edge fractions of the same cell (one vertex, two edges).

    For two edges (columns 1, 2) the contact fractions fix H: the normal lines through the contacts meet
    at ``H = P1 + alpha n1``, ``alpha = (P2 - P1) . e2 / (n1 . e2)``, affine in the fractions, so over a
    cell of fractions H lies in the parallelogram of its four corners.  When V is outside it, the
    directions ``+-(H - V)`` lie in the cone from V spanned by the corners (narrower than pi), or in
    its opposite; the vertex's direction cell is cut down to the hull of its overlaps with those
    (empty: the cell holds no grip).  Returns ``(lo, hi, empty)``."""
    P1, P2 = P[..., 1, :], P[..., 2, :]                            # (m, C, 4, 2)
    n1 = n[:, None, None, 1]
    e2 = (P[..., 2, :][:, :, 1] - P[..., 2, :][:, :, 0])[:, :, None]  # corners (0, 1) differ in t2
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = ((P2 - P1) * e2).sum(-1) / (n1 * e2).sum(-1)
    H = P1 + alpha[..., None] * n1
    Hc = H[:, :, [0, 2, 3, 1]]                                     # corners in cyclic order
    Vb = V[:, None, None, :]
    ed = np.roll(Hc, -1, axis=2) - Hc
    rv = Vb - Hc

    def cr(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    orient = np.sign(cr(ed[:, :, 0], ed[:, :, 1]))[..., None]
    side = orient * cr(ed, rv)
    tol = 1e-9 * np.linalg.norm(ed, axis=-1) * np.linalg.norm(rv, axis=-1)
    outside = (side < -tol).any(axis=-1) & (orient[..., 0] != 0) & np.isfinite(H).all(axis=(-1, -2))
    r = Hc - Vb
    ref = np.arctan2(r[..., 1].sum(-1), r[..., 0].sum(-1))
    rel = np.angle(np.exp(1j * (np.arctan2(r[..., 1], r[..., 0]) - ref[..., None])))
    y0, Ly = ref + rel.min(-1), rel.max(-1) - rel.min(-1)
    x0, Lx = lo[..., 0], hi[..., 0] - lo[..., 0]
    s1, e1 = _arc_overlap(x0, Lx, y0, Ly)
    s2, e2_ = _arc_overlap(x0, Lx, y0 + np.pi, Ly)
    start = np.minimum(np.where(s1 <= e1, s1, np.inf), np.where(s2 <= e2_, s2, np.inf))
    end = np.maximum(np.where(s1 <= e1, e1, -np.inf), np.where(s2 <= e2_, e2_, -np.inf))
    use = outside & (Ly < np.pi)
    empty = use & ~(start <= end)
    lo, hi = lo.copy(), hi.copy()
    ok = use & (start <= end)
    lo[..., 0] = np.where(ok, x0 + start, lo[..., 0])
    hi[..., 0] = np.where(ok, x0 + end, hi[..., 0])
    return lo, hi, empty


def _cone_from(W, Y):
    """``(start, width, ok)`` of the cone from the points ``W`` (..., 2) spanned by the points ``Y``
    (..., k, 2); ``ok`` only where every point is within a right angle of the direction to their mean,
    which puts W outside their convex hull (then the cone, narrower than pi, is the corners' cone)."""
    r = Y - W[..., None, :]
    ref = np.arctan2(r[..., 1].sum(-1), r[..., 0].sum(-1))
    rel = np.angle(np.exp(1j * (np.arctan2(r[..., 1], r[..., 0]) - ref[..., None])))
    ok = (np.abs(rel) < np.pi / 2 - 1e-9).all(-1) & np.isfinite(r).all(axis=(-1, -2))
    return ref + rel.min(-1), rel.max(-1) - rel.min(-1), ok


def _narrow(x0, Lx, y0, Ly):
    """Hull (relative to ``x0``) of the overlaps of the arc ``[x0, x0 + Lx]`` with ``[y0, y0 + Ly]`` and
    its opposite; ``start > end`` when both are empty."""
    s1, e1 = _arc_overlap(x0, Lx, y0, Ly)
    s2, e2 = _arc_overlap(x0, Lx, y0 + np.pi, Ly)
    start = np.minimum(np.where(s1 <= e1, s1, np.inf), np.where(s2 <= e2, s2, np.inf))
    end = np.maximum(np.where(s1 <= e1, e1, -np.inf), np.where(s2 <= e2, e2, -np.inf))
    return start, end


def _couple_two_vertices(lo, hi, frac, V, e):
    """Narrow each vertex's direction cell with the other's cell and the edge's fraction cell.

    H lies on a line through V_a with angle in a's cell (either way: two half-wedges) and in the strip of
    H whose fraction on the edge is in the cell ``[t_lo, t_hi]``.  Along a ray ``V_a + rho d`` the
    fraction is ``f(V_a) + rho (d . e) / |e|^2``; when ``d . e`` keeps one strict sign over the cell's
    two boundary rays (cells are narrower than pi) every ray meets the strip in one segment (or none,
    for all rays alike), so the half-wedge's part of the strip is the convex hull of the four end points
    on the boundary rays.  The directions from V_b to it (when V_b is outside, :func:`_cone_from`), or
    their opposites, bound b's direction; b's cell is cut to the hull of the overlaps of both halves
    (empty: no grip in the cell).  A half-wedge meeting the strip in an unbounded set, or a V_b not
    provably outside, leaves b's cell as it is.  Returns ``(lo, hi, empty)``."""
    t_lo, t_hi = frac[..., 0], frac[..., -1]                      # (m, C)
    ee = (e * e).sum(-1)[:, None]
    new_lo, new_hi = lo.copy(), hi.copy()
    empty = np.zeros(lo.shape[:2], dtype=bool)
    for a, b in ((0, 1), (1, 0)):
        Va, Vb = V[:, None, a], V[:, None, b]                      # (m, 1, 2)
        fV = ((Va - V[:, None, 2]) * e[:, None]).sum(-1) / ee      # fraction of V_a on the edge's line
        start, end = np.full(lo.shape[:2], np.inf), np.full(lo.shape[:2], -np.inf)
        usable = np.ones(lo.shape[:2], dtype=bool)
        for flip in (0.0, np.pi):
            ang = np.stack([lo[..., a], hi[..., a]], -1) + flip    # (m, C, 2) boundary rays
            d = np.stack([np.cos(ang), np.sin(ang)], -1)           # (m, C, 2, 2)
            g = (d * e[:, None, None]).sum(-1) / ee[..., None]
            same = ((g > 0).all(-1) | (g < 0).all(-1))
            usable &= same
            with np.errstate(divide="ignore", invalid="ignore"):
                r1, r2 = (t_lo[..., None] - fV[..., None]) / g, (t_hi[..., None] - fV[..., None]) / g
            rmin, rmax = np.maximum(np.minimum(r1, r2), 0.0), np.maximum(r1, r2)
            meets = (rmin <= rmax).all(-1)
            pts = np.concatenate([Va[:, :, None] + rmin[..., None] * d, Va[:, :, None] + rmax[..., None] * d], -2)
            y0, Ly, ok = _cone_from(np.broadcast_to(Vb, pts.shape[:2] + (2,)), pts)
            usable &= ~meets | ok
            s_, e_ = _narrow(lo[..., b], hi[..., b] - lo[..., b], y0, Ly)
            s_, e_ = np.where(meets & ok, s_, np.inf), np.where(meets & ok, e_, -np.inf)
            start, end = np.minimum(start, s_), np.maximum(end, e_)
        cut = usable & (start <= end)
        empty |= usable & ~(start <= end)
        new_lo[..., b] = np.where(cut, lo[..., b] + start, new_lo[..., b])
        new_hi[..., b] = np.where(cut, lo[..., b] + end, new_hi[..., b])
    return new_lo, new_hi, empty


def _grid(nv: int, cells: int, tcells: int) -> np.ndarray:
    """Cell indices: direction cells for the ``nv`` vertex columns, fraction cells for the edge columns."""
    axes = [range(cells)] * nv + [range(tcells)] * (3 - nv)
    return np.array(list(product(*axes)), dtype=float)


def arc_lower_bounds(features, idx: np.ndarray, objective: str, cells: int = 2, tcells: int | None = None
                     ) -> np.ndarray:
    """Certified lower bound (units ``W/mu``) of each triple ``features[idx[m]]`` (module docstring).

    Vertex arcs are cut into ``cells`` cells, edges' admissible fractions into ``tcells``; a cell is a
    product of one cell per feature, a superset of the grips it holds.  H ties the fractions and the
    vertex directions together: with one vertex the two edge fractions fix H (:func:`_couple_vertex`),
    with two the other vertex's wedge and the edge's strip hold H (:func:`_couple_two_vertices`); the
    direction cells are cut down accordingly, and cells left empty hold no grip.  Triples with two edges also get
    ``max >= c / (1 + c)``, ``c = cos(gamma / 2)``, ``gamma`` the angle between the two normals
    (:func:`bounds.two_normal_share_bound`, true for any third direction).
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # degenerate cells: inf/nan, masked
        return _arc_lower_bounds(features, idx, objective, cells, cells if tcells is None else tcells)


def _arc_lower_bounds(features, idx, objective: str, cells: int, tcells: int) -> np.ndarray:
    idx = np.asarray(idx, dtype=int).reshape(-1, 3)
    out = np.full(len(idx), np.inf)
    th_f, w_f = feature_arcs(features)
    isv_f = np.array([f.kind == "V" for f in features], dtype=bool)
    pos_f = np.array([f.a for f in features], dtype=float).reshape(-1, 2)
    e_f = np.array([f.e if f.kind == "E" else (0.0, 0.0) for f in features], dtype=float).reshape(-1, 2)
    n_f = np.array([f.n if f.kind == "E" else (0.0, 0.0) for f in features], dtype=float).reshape(-1, 2)
    flo = np.array([f.lo if f.kind == "E" else 0.0 for f in features])
    fhi = np.array([f.hi if f.kind == "E" else 0.0 for f in features])
    nv_all = isv_f[idx].sum(axis=1)
    for nv in (1, 2, 3):
        rows = np.flatnonzero(nv_all == nv)
        if not len(rows):
            continue
        # vertices first (the bound does not depend on the order: both orientations are tried)
        order = np.argsort(~isv_f[idx[rows]], axis=1, kind="stable")
        ii = np.take_along_axis(idx[rows], order, axis=1)
        th, w = th_f[ii], w_f[ii]
        grid = _grid(nv, cells, tcells)[None]                       # (1, C, 3)
        vert = np.arange(3) < nv
        step = np.where(vert, w / cells, 0.0)[:, None, :]
        lo = th[:, None, :] + np.where(vert, grid, 0.0) * step
        # fractions of the edge columns on their cells, and the contacts at the cells' corners
        tstep = ((fhi - flo)[ii] / tcells)[:, None, :]
        t0 = flo[ii][:, None, :] + np.where(vert, 0.0, grid) * tstep
        corners = np.array(list(product((0.0, 1.0), repeat=3 - nv)), dtype=float).reshape(2 ** (3 - nv), 3 - nv)
        frac = np.zeros(t0.shape[:2] + (len(corners), 3))
        frac[..., nv:] = t0[:, :, None, nv:] + corners[None, None] * tstep[:, :, None, nv:]
        P = pos_f[ii][:, None, None] + frac[..., None] * e_f[ii][:, None, None]   # (m, C, corners, 3, 2)
        hi = lo + step
        empty = np.zeros(lo.shape[:2], dtype=bool)
        if nv == 1:
            lo, hi, empty = _couple_vertex(lo, hi, P, pos_f[ii][:, 0], n_f[ii])
        elif nv == 2:
            lo, hi, empty = _couple_two_vertices(lo, hi, frac[..., 2], pos_f[ii], e_f[ii][:, 2])
        lb = np.where(empty, np.inf, cell_bounds(lo, hi, lam_lower(P), objective)).min(axis=1)
        if nv == 1 and objective == "max":
            gamma = np.abs(np.angle(np.exp(1j * (th[:, 1] - th[:, 2]))))
            c = np.cos(gamma / 2)
            lb = np.maximum(lb, np.where(np.isfinite(lb), c / (1 + c), np.inf))
        out[rows] = lb * (1 - 1e-9)
    return out
