"""A second-order upper bound of ε over a fraction box (the proof phase of the branch and bound).

**Why.**  The first-order bound of :mod:`.bnb` fixes the candidate normals at the box centre, so at a
max–min optimum (several facets active, ε has a kink) it overestimates by O(box width) and the gap closes
only with boxes of the gap's size.  This bound lets the normals move with the grip and is exact to
O(width²) wherever the facets are stable.

**Affine rows.**  Every primitive wrench is ``ω(s) = (d, τ(s))``, force constant, torque affine in its own
contact's fraction.  A candidate normal ``c_r(s) = (P_b1 − P_a1) × (P_b2 − P_a2)`` (a triple's normal for
L1; a triangle's normal or two edges of different cones for L∞, :func:`.geometry.candidate_pairs`, both
signs) is affine in ``s``: its z part is a product of force parts, its x and y parts are force parts times
torque differences.  The *pieces* ``p_rm(s) = c_r(s)·ω_m(s) = det(P_b1 − P_a1, P_b2 − P_a2, ω_m)`` are
affine too (expand along the torque column: the cofactors are force-only).

**Lemma.**  For every grip ``s`` with ε(s) > 0 and every row r with ``c_r(s) ≠ 0``:
``ε(s) ≤ h_s(c_r(s))/‖c_r(s)‖`` (the inscribed ball lies in every half-space), and
``‖c_r‖·h_s(c_r/‖c_r‖) = H_r(s)`` with ``H_r = max_m p_rm`` (L1) or ``Σ_c max(0, p_rc+, p_rc−)`` (L∞).

**Bound on a box B** with centre s0.  (i) Choose at s0, for each max in ``H_r``, the piece that attains
it; then ``max_j p_j(s) ≤ p_sel(s) + max(0, max_j max_B (p_j − p_sel))`` (each difference affine, its
maximum over B at a corner), so ``H_r(s) ≤ A_r(s)`` with ``A_r`` affine (the excess is 0 wherever the chosen
pieces dominate throughout B, e.g. r a facet of the right orientation on all of B).  (ii) With the unit
``g_r = c_r(s0)/‖c_r(s0)‖``, ``‖c_r(s)‖ ≥ G_r(s) := g_r·c_r(s)`` (Cauchy–Schwarz), affine; keep the rows
with ``G_r > 0`` on B (checked at the corners).  Then for s ∈ B with e = ε(s) > 0:
``A_r(s) ≥ e‖c_r(s)‖ ≥ e·G_r(s)`` for each kept r.  (iii) For any weights ``y ≥ 0`` over kept rows,
``Σ y A(s) ≥ e·Σ y G(s)``, so ``e ≤ max_B ΣyA/ΣyG``; a linear-fractional function with positive
denominator is quasi-linear, so that maximum is attained at a corner of B.  Hence

    ε ≤ U_y(B) := max over the corners of B of  Σ_r y_r A_r / Σ_r y_r G_r        on all of B,

for *every* such y — the weights need not be optimal for the bound to be rigorous.  Single rows
(``y = e_r``) give the plain bound; the weights that make U_y small at a max–min kink are the duals of
the LP ``max z s.t. z ≤ A_r(s) − t·G_r(s), s ∈ B`` (at a level t, here the incumbent: a negative optimum
means ε < t on B), solved for all boxes at once as one block-diagonal LP with HiGHS.  The LP's accuracy
does not matter: its duals are only a choice of y, and U_y is evaluated here exactly.
The slack of (ii) is O(width²) (a norm's tangent plane), the excess of (i) is 0 at stable facets.
Grips without closure (ε ≤ 0) lie below every positive threshold, so the bound is reported as
``max(U, 0)``; the branch and bound uses it only against a positive incumbent.  Any subset of rows gives a
bound, so only the rows smallest at the centre are built.  Degenerate optima (four coplanar wrenches)
would leave the excess of (i) at O(width); no bundled or benchmark case needs more than this.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from optigrip.formulations.friction.geometry import dot3, normals

#: Rows kept per box for the LP (smallest single-row ratio at the centre first).
LP_ROWS = 10
#: Rows built per box (smallest ``h(c_r)/‖c_r‖`` at the centre first).
ROWS_KEPT = 14
#: Relative widening of every bound for floating-point rounding (the quantities are O(1) sums of a few
#: products, so their rounding error is a few 1e-16 relative; this is far above it and far below the gap).
SAFETY = 1e-12


@dataclass(frozen=True)
class AffineRows:
    """Per candidate (axis 0): the signed candidate normals ``c`` (C×R×3×(k+1)) and pieces ``p``
    (C×R×m×(k+1)) as affine functions of the fractions — index 0 the constant, 1..k the slopes."""

    c: np.ndarray
    p: np.ndarray
    w: np.ndarray  # the wrenches, C×m×3×(k+1)
    quality: str
    per: int


def affine_rows(D: np.ndarray, Z0: np.ndarray, Z1: np.ndarray, owner: np.ndarray, quality: str,
                per: int) -> AffineRows:
    """Coefficients of ``c_r`` and ``p_rm`` from their values at ``s = 0`` and at the unit fractions (exact
    for affine functions, see the module docstring)."""
    k = int(owner.max()) + 1
    vals_c, vals_p, vals_w = [], [], []
    for j in range(-1, k):
        tz = Z0 + (Z1 * (owner == j) if j >= 0 else 0.0)
        W = np.concatenate([D, tz[..., None]], axis=-1)
        U = normals(W, quality, per)
        vals_c.append(U)
        vals_p.append(dot3(U, W))
        vals_w.append(W)
    c = np.stack([vals_c[0]] + [v - vals_c[0] for v in vals_c[1:]], axis=-1)
    p = np.stack([vals_p[0]] + [v - vals_p[0] for v in vals_p[1:]], axis=-1)
    w = np.stack([vals_w[0]] + [v - vals_w[0] for v in vals_w[1:]], axis=-1)
    return AffineRows(c, p, w, quality, per)


def _at(coef: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """Affine coefficients (N, …, k+1) at points ``s1 = [1, s]`` (N×(k+1))."""
    shape = (s1.shape[0],) + (1,) * (coef.ndim - 2) + (s1.shape[1],)
    return (coef * s1.reshape(shape)).sum(-1)


def _box_max(coef: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Exact maximum over the box of affine functions (N, …, k+1)."""
    shape = (lo.shape[0],) + (1,) * (coef.ndim - 2) + (lo.shape[1],)
    sl = coef[..., 1:]
    return coef[..., 0] + np.maximum(sl * lo.reshape(shape), sl * hi.reshape(shape)).sum(-1)


def _box_min(coef, lo, hi):
    return -_box_max(-coef, lo, hi)


def _support_from_pieces(p0: np.ndarray, quality: str, per: int) -> np.ndarray:
    if quality == "l1":
        return p0.max(-1)
    return np.maximum(p0.reshape(p0.shape[:-1] + (-1, per)).max(-1), 0.0).sum(-1)


def rows_on_box(ar: AffineRows, cid: np.ndarray, lo: np.ndarray, hi: np.ndarray, top: int | None = ROWS_KEPT):
    """``(A, G, ok)``: the affine numerators and denominators (N×R'×(k+1)) of the box's rows, and which
    rows are kept (``G > 0`` on the box, ``c_r(s0) ≠ 0``).  Only the ``top`` rows of smallest
    ``h(c_r)/‖c_r‖`` at the centre are built (any subset of rows gives a bound; these are the ones that
    can be small on the box)."""
    N = len(cid)
    s1 = np.concatenate([np.ones((N, 1)), 0.5 * (lo + hi)], axis=1)
    c0 = _at(ar.c[cid], s1)
    norm = np.linalg.norm(c0, axis=-1)
    ok = norm > 1e-14 * max(1.0, float(norm.max(initial=0.0)))
    if top is not None and top < c0.shape[1]:
        p0 = dot3(c0, _at(ar.w[cid], s1))
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(ok, _support_from_pieces(p0, ar.quality, ar.per) / norm, np.inf)
        pick = np.argpartition(ratio, top - 1, axis=1)[:, :top]
        cc, pp = ar.c[cid[:, None], pick], ar.p[cid[:, None], pick]
        c0, norm, ok = np.take_along_axis(c0, pick[..., None], 1), np.take_along_axis(norm, pick, 1), \
            np.take_along_axis(ok, pick, 1)
    else:
        cc, pp = ar.c[cid], ar.p[cid]
    p0 = _at(pp, s1)
    N, R, m, k1 = pp.shape
    g = c0 / np.where(ok, norm, 1.0)[..., None]
    G = (g[..., None] * cc).sum(-2)
    rows = np.arange(R)[None, :, None]
    nn = np.arange(N)[:, None, None]
    if ar.quality == "l1":
        sel = p0.argmax(-1)
        chosen = pp[nn[..., 0], rows[..., 0], sel]  # N×R×k1
        excess = np.maximum(_box_max(pp - chosen[:, :, None, :], lo, hi).max(-1), 0.0)
        A = chosen.copy()
    else:
        per = ar.per
        kc = m // per
        opts = np.concatenate([np.zeros((N, R, kc, 1, k1)), pp.reshape(N, R, kc, per, k1)], axis=3)
        sel = _at(opts.reshape(N, R, kc * (per + 1), k1), s1).reshape(N, R, kc, per + 1).argmax(-1)
        chosen = np.take_along_axis(opts, sel[..., None, None], axis=3)  # N×R×kc×1×k1
        excess = np.maximum(_box_max(opts - chosen, lo, hi).max(-1), 0.0).sum(-1)
        A = chosen[:, :, :, 0, :].sum(2)
    A[..., 0] += excess
    ok &= _box_min(G, lo, hi) > 0
    return A, G, ok


def corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """N×2^k×(k+1): ``[1, corner]`` of every box."""
    k = lo.shape[1]
    pick = np.array(list(product((0, 1), repeat=k)), dtype=bool)
    pts = np.where(pick[None], hi[:, None, :], lo[:, None, :])
    return np.concatenate([np.ones(pts.shape[:2] + (1,)), pts], axis=-1)


def weighted_bound(A: np.ndarray, G: np.ndarray, y: np.ndarray, cs: np.ndarray) -> np.ndarray:
    """``U_y`` per box for weights ``y`` (N×R, zero on rows not kept); +inf where ``Σ y G`` is not positive
    at every corner."""
    num = np.einsum("nr,nrk,nck->nc", y, A, cs)
    den = np.einsum("nr,nrk,nck->nc", y, G, cs)
    good = (den > 0).all(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(good, (num / np.where(den > 0, den, 1.0)).max(-1), np.inf)


def single_row_bound(A, G, ok, cs) -> np.ndarray:
    """``min_r U_{e_r}`` per box (+inf if no row is kept)."""
    num = np.einsum("nrk,nck->nrc", A, cs)
    den = np.einsum("nrk,nck->nrc", G, cs)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(ok, (num / np.where(den > 0, den, 1.0)).max(-1), np.inf)
    return r.min(-1)


def lp_weights(A, G, ok, lo, hi, level: np.ndarray, rows: int = LP_ROWS) -> np.ndarray:
    """Weights y (N×R) from the duals of ``max z s.t. z ≤ A_r(s) − level·G_r(s), s ∈ B`` for every box at
    once (one block-diagonal HiGHS LP over the ``rows`` best kept rows of each box)."""
    N, R, k1 = A.shape
    k = k1 - 1
    s1 = np.concatenate([np.ones((N, 1)), 0.5 * (lo + hi)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(ok, (A * s1[:, None, :]).sum(-1) / (G * s1[:, None, :]).sum(-1), np.inf)
    nr = min(rows, R)
    pick = np.argsort(ratio, axis=1)[:, :nr]
    valid = np.take_along_axis(ok, pick, 1)
    L = np.take_along_axis(A, pick[..., None], 1) - level[:, None, None] * np.take_along_axis(G, pick[..., None], 1)
    # variables per box: s (k), z (in units of the box's row scale);  rows: z − L_slope·s ≤ L_const
    scale = np.where(valid, np.abs(L[..., 0]) + np.abs(L[..., 1:]).sum(-1), 0.0).max(-1)
    scale = np.where(scale > 0, scale, 1.0)[:, None, None]
    L = L / scale
    nv = k + 1
    coef = np.concatenate([-L[..., 1:], np.ones((N, nr, 1))], axis=-1)
    coef[~valid] = np.r_[np.zeros(k), 1.0]
    b = np.where(valid, L[..., 0], 1e3)  # rows not kept: z ≤ 1e3, never binding
    bounds_lo = np.c_[lo, np.full((N, 1), -1e3)].ravel()
    bounds_hi = np.c_[hi, np.full((N, 1), 1e3)].ravel()
    dual = _solve_rowwise(np.tile(np.r_[np.zeros(k), -1.0], N), coef.reshape(N * nr, nv), nv, nr,
                          b.ravel(), bounds_lo, bounds_hi)
    y = np.zeros((N, R))
    if dual is None:
        return y
    np.put_along_axis(y, pick, np.maximum(dual.reshape(N, nr), 0.0) * valid, 1)
    return y


def _solve_rowwise(cost, coef, nv: int, nr: int, upper, col_lo, col_hi) -> np.ndarray | None:
    """``min cost·x s.t. rows ≤ upper, col_lo ≤ x ≤ col_hi`` with HiGHS (through SciPy, which keeps HiGHS
    quiet), rows of block b over columns ``b·nv … b·nv + nv − 1`` (``coef``: one row per line); the rows'
    multipliers (≥ 0 up to the solver's accuracy), or None."""
    n_rows = coef.shape[0]
    block = np.arange(n_rows) // nr
    M = sp.csr_matrix((coef.ravel(), (block[:, None] * nv + np.arange(nv)).ravel(), np.arange(n_rows + 1) * nv),
                      shape=(n_rows, len(cost)))
    res = linprog(cost, A_ub=M, b_ub=upper, bounds=np.column_stack([col_lo, col_hi]), method="highs")
    if res.status != 0 or res.ineqlin is None:
        return None
    return -np.asarray(res.ineqlin.marginals)


def box_bound(ar: AffineRows, cid, lo, hi, level=None, chunk: int = 2048) -> np.ndarray:
    """The rigorous second-order upper bound of ε (clamped at 0 from below) on each box; ``level`` (per box)
    is the LP's level, e.g. the incumbent — without it only single rows are used.  Boxes go ``chunk`` at a
    time (the rows' arrays are boxes × rows × wrenches × (k+1)).  The result is widened by a relative
    ``SAFETY`` so that rounding in the exact evaluation cannot make it smaller than the true bound."""
    out = np.empty(len(cid))
    lv = None if level is None else np.broadcast_to(np.asarray(level, float), (len(cid),))
    for a in range(0, len(cid), chunk):
        sl = slice(a, a + chunk)
        A, G, ok = rows_on_box(ar, cid[sl], lo[sl], hi[sl])
        cs = corners(lo[sl], hi[sl])
        ub = single_row_bound(A, G, ok, cs)
        if lv is not None:
            todo = np.flatnonzero(ub > lv[sl])
            if len(todo):
                y = lp_weights(A[todo], G[todo], ok[todo], lo[sl][todo], hi[sl][todo], lv[sl][todo])
                ub[todo] = np.minimum(ub[todo], weighted_bound(A[todo], G[todo], y, cs[todo]))
        out[sl] = ub
    return np.maximum(out + SAFETY * np.abs(out), 0.0)
