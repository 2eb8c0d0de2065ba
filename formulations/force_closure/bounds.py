"""Rigorous upper bounds on the Ferrari–Canny ε of four frictionless fingers on edges, per edge triple
and per cell of fractions, vectorised over all triples and quadruples of a polygon's edges.

Notation (docs/theory.md §3): finger ``k`` on edge ``e_k`` pushes along the unit inward normal ``d_k`` with torque
``τ_k = τ0_k + a_k τ1_k`` at fraction ``a_k``; its wrench is ``w_k = (d_k, λ τ_k)``.  For a sorted edge
triple ``(i, j, l)`` the face of the three wrenches has

* signed volume ``D(a) = det(w_i, w_j, w_l) = λ (τ_i c(d_j, d_l) + τ_j c(d_l, d_i) + τ_l c(d_i, d_j))``
  (``c`` the 2-D cross product), **affine** in the triple's fractions, and
* normal ``n(a) = (w_j − w_i) × (w_l − w_i)``, whose x and y components are affine in the fractions and
  whose z component ``c(d_j − d_i, d_l − d_i)`` is constant — ``n`` is an **affine** map of ``a``.

With orientation sign ``σ = ±1`` the face's signed distance is ``r(a) = σ D(a) / ‖n(a)‖``; a grip is
in force closure exactly when, for one ``s``, all four faces ``m`` have ``r_m > 0`` with
``σ_m = s (−1)^m``, and then ``ε = min_m r_m`` (the NLP's pieces, :mod:`.nlp`).

**Bound of one face over a box** ``B`` of fractions (:func:`face_bounds`).  Let
``N⁺ = max_B σ D`` (exact: an affine function's maximum over a box is taken coordinate by coordinate).

* If ``N⁺ ≤ 0`` then ``r ≤ 0`` on ``B``; the bound is 0.
* Else take any ``L`` with ``0 ≤ L ≤ min_B ‖n‖``; then ``r(a) ≤ σD(a)/‖n(a)‖ ≤ N⁺ / ‖n(a)‖ ≤ N⁺ / L``
  (``+∞`` if ``L = 0``).  Two such ``L`` are used and the larger kept:

  - *interval*: every component ``n_c`` is affine, so its range over ``B`` is an exact interval
    ``[lo_c, hi_c]``; ``|n_c| ≥ dist(0, [lo_c, hi_c])`` and ``‖n‖² = Σ n_c² ≥ Σ dist(0, [lo_c, hi_c])²``;
  - *tangent plane*: for any unit ``u``, ``‖n‖ ≥ u·n`` (Cauchy–Schwarz), and ``u·n(a)`` is affine, so its
    exact minimum over ``B`` is a lower bound of ``‖n‖``; ``u`` is ``n`` at the centre of ``B``
    normalised (the tangent plane of the convex ``‖n(a)‖`` there).

**Bound of a quadruple** (:func:`quadruple_bounds`).  Split every finger's fraction interval into
``G`` equal parts (``G = 2``: a 2×2×2 grid per triple, 16 cells per quadruple).  Every ``a`` in the
quadruple's box lies in some cell ``C``, and there ``ε_s(a) = min_m r_m(a) ≤ min_m U_m(C|m)`` where
``U_m`` is face ``m``'s bound over ``C`` restricted to the face's three fingers.  Hence
``max_box ε_s ≤ max_C min_m U_m(C|m)``, and the quadruple's bound is the larger over ``s``.  A bound
``≤ 0`` proves that the orientation admits no closure anywhere in the box (it replaces the sign-test LP).

The affine maps are taken numerically (evaluation at the box origin and unit offsets, like
:func:`.certificate.affine_faces`), not from the NLP's symbolic faces.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.edges import EdgeArrays

#: Relative slack added to every bound to cover floating-point rounding of the affine maps.
ROUND = 1e-12


def _cross2(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def wrenches(ed: EdgeArrays, edges: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Wrenches (..., k, 3) of fingers on ``edges`` (..., k) at fractions ``at`` (..., k)."""
    tau = ed.tau0[edges] + at * ed.tau1[edges]
    return np.concatenate([ed.n[edges], (ed.torque_weight * tau)[..., None]], axis=-1)


def face_values(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(D, n)`` of the face through wrenches ``w[..., 0:3, :]``: its det and normal."""
    a, b, c = w[..., 0, :], w[..., 1, :], w[..., 2, :]
    n = np.cross(b - a, c - a)
    return np.einsum("...i,...i", n, a), n


def epsilon(ed: EdgeArrays, edges: np.ndarray, at: np.ndarray, orientation=None) -> np.ndarray:
    """Exact ε of quadruples (..., 4) at fractions (..., 4): ``max(0, max_s min_m s(−1)^m D_m/‖n_m‖)``.

    With ``orientation`` (an int or array) the signed value ``min_m s(−1)^m D_m/‖n_m‖`` of that
    orientation alone (negative outside closure), e.g. an NLP start's epigraph value.
    """
    w = wrenches(ed, edges, at)
    r, flat = [], None
    for m in range(4):
        D, n = face_values(w[..., [k for k in range(4) if k != m], :])
        norm = np.linalg.norm(n, axis=-1)
        tiny = norm <= 1e-14 * (1.0 + np.abs(w).max(axis=(-1, -2)))  # three collinear wrenches: no closure
        flat = tiny if flat is None else flat | tiny
        with np.errstate(divide="ignore", invalid="ignore"):
            r.append((-1) ** m * D / np.where(tiny, 1.0, norm))
    r = np.stack(r, axis=-1)
    if orientation is not None:
        return np.where(flat, -np.inf, np.min(np.asarray(orientation)[..., None] * r, axis=-1))
    return np.where(flat, 0.0, np.maximum(0.0, np.maximum(r.min(axis=-1), (-r).min(axis=-1))))


@dataclass(frozen=True)
class AffineFaces:
    """``D(a) = D0 + D1·a`` and ``n(a) = N0 + N1 a`` for a set of edge triples (T rows)."""

    D0: np.ndarray  # (T,)
    D1: np.ndarray  # (T, 3)
    N0: np.ndarray  # (T, 3)
    N1: np.ndarray  # (T, 3 comps, 3 fractions)


def affine_faces(ed: EdgeArrays, triples: np.ndarray) -> AffineFaces:
    """The affine maps of every triple's face (evaluation at 0 and at the unit offsets)."""
    T = len(triples)
    zero = np.zeros((T, 3))
    D0, N0 = face_values(wrenches(ed, triples, zero))
    D1, N1 = np.empty((T, 3)), np.empty((T, 3, 3))
    for q in range(3):
        e = np.zeros((T, 3))
        e[:, q] = 1.0
        Dq, Nq = face_values(wrenches(ed, triples, e))
        D1[:, q], N1[:, :, q] = Dq - D0, Nq - N0
    return AffineFaces(D0, D1, N0, N1)


def _affine_range(c0, c1, lo, hi):
    """Exact min and max of ``c0 + c1·a`` over the box ``lo ≤ a ≤ hi`` (last axis: the fractions)."""
    a, b = c1 * lo, c1 * hi
    return c0 + np.minimum(a, b).sum(-1), c0 + np.maximum(a, b).sum(-1)


def face_bounds(af: AffineFaces, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Upper bounds (T, 2) of ``σ D/‖n‖`` over the boxes ``[lo, hi]`` (T, 3), for ``σ = +1, −1``.

    See the module docstring for the proof; the bound is 0 where ``σD ≤ 0`` on the whole box.
    """
    dmin, dmax = _affine_range(af.D0, af.D1, lo, hi)
    nlo, nhi = _affine_range(af.N0, af.N1, lo[:, None, :], hi[:, None, :])  # (T, 3 comps)
    gap = np.maximum(0.0, np.maximum(nlo, -nhi))
    L = np.sqrt((gap ** 2).sum(-1))
    mid = 0.5 * (lo + hi)
    nc = af.N0 + np.einsum("tcq,tq->tc", af.N1, mid)
    norm_c = np.linalg.norm(nc, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(norm_c[:, None] > 0, nc / norm_c[:, None], 0.0)
    tan_lo, _ = _affine_range((u * af.N0).sum(-1), np.einsum("tc,tcq->tq", u, af.N1), lo, hi)
    L = np.maximum(L, tan_lo)
    scale = np.abs(af.D0) + np.abs(af.D1).sum(-1) * np.maximum(np.abs(lo), np.abs(hi)).max(-1)
    out = np.empty((len(lo), 2))
    for k, top in enumerate((dmax, -dmin)):
        top = top + ROUND * scale
        with np.errstate(divide="ignore", invalid="ignore"):
            val = np.where(L > 0, top / L, np.inf)
        out[:, k] = np.where(top <= 0, 0.0, val)
    return out


def cell_boxes(lo: np.ndarray, hi: np.ndarray, grid: int) -> tuple[np.ndarray, np.ndarray]:
    """Sub-boxes (T, grid³, 3) of each triple's box (T, 3), cell index ``(b0·grid + b1)·grid + b2``."""
    t = np.linspace(0.0, 1.0, grid + 1)
    idx = np.array([(i, j, k) for i in range(grid) for j in range(grid) for k in range(grid)])
    w = (hi - lo)[:, None, :]
    return lo[:, None, :] + t[idx][None] * w, lo[:, None, :] + t[idx + 1][None] * w


class TripleTable:
    """Face bounds of every sorted rank triple (rows of :func:`triples`), per sign ``σ`` and per cell.

    ``ed`` is a search's :class:`EdgeArrays` in rank order (:meth:`EdgeArrays.take`), so every face of a
    rank-sorted quadruple is a rank-sorted triple and a row of the table.  ``table`` (T, 2, grid³) holds the
    bounds rounded up to float32 (valid, and half the memory); ``index`` maps a sorted rank triple to its row;
    ``expanded`` spreads them over the quadruple cells (:func:`quadruple_bounds`).
    """

    def __init__(self, ed: EdgeArrays, grid: int = 2, chunk: int = 20_000):
        self.ed, self.grid = ed, grid
        m = len(ed)
        tri, _ = _triples(m)
        self.index = np.full((m, m, m), -1, dtype=np.int32)
        self.index[tri[:, 0], tri[:, 1], tri[:, 2]] = np.arange(len(tri), dtype=np.int32)
        tab = np.empty((len(tri), 2, grid ** 3), dtype=np.float32)
        for i in range(0, len(tri), chunk):
            exact = self._compute(tri[i:i + chunk])
            t32 = exact.astype(np.float32)
            tab[i:i + chunk] = np.where(t32 < exact, np.nextafter(t32, np.float32(np.inf)), t32)
        self.table = tab
        maps = _cell_maps(grid)
        #: ``expanded[σ][m]``: per row, face ``m``'s bound in each of the quadruple's ``grid⁴`` cells
        self.expanded = [[np.ascontiguousarray(tab[:, sig][:, maps[f]]) for f in range(4)] for sig in range(2)]

    def ids(self, triples: np.ndarray) -> np.ndarray:
        return self.index[triples[:, 0], triples[:, 1], triples[:, 2]]

    def _compute(self, triples: np.ndarray) -> np.ndarray:
        ed = self.ed
        af = affine_faces(ed, triples)
        blo, bhi = cell_boxes(ed.lo[triples], ed.hi[triples], self.grid)
        cells = blo.shape[1]
        rep = AffineFaces(*(np.repeat(x, cells, axis=0) for x in (af.D0, af.D1, af.N0, af.N1)))
        fb = face_bounds(rep, blo.reshape(-1, 3), bhi.reshape(-1, 3)).reshape(len(triples), cells, 2)
        return fb.transpose(0, 2, 1)


def quadruple_bounds(table: TripleTable, quads: np.ndarray, chunk: int = 100_000
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (Q, 2) per orientation ``s = +1, −1`` of rank-sorted quadruples, and the best cell (Q, 2).

    Face ``m``'s bounds come from :attr:`TripleTable.expanded` (its row spread over the ``grid⁴`` quadruple
    cells: finger ``m``'s cell does not change it)."""
    bounds = np.empty((len(quads), 2))
    best = np.empty((len(quads), 2), dtype=np.int64)
    faces = [[k for k in range(4) if k != m] for m in range(4)]
    for start in range(0, len(quads), chunk):
        q = quads[start:start + chunk]
        ids = [table.ids(q[:, f]) for f in faces]
        for si, s in enumerate((1, -1)):
            acc = None
            for m in range(4):
                v = table.expanded[0 if s * (-1) ** m > 0 else 1][m][ids[m]]
                acc = v if acc is None else np.minimum(acc, v, out=acc)
            cell = acc.argmax(axis=1)
            best[start:start + len(q), si] = cell
            bounds[start:start + len(q), si] = acc[np.arange(len(acc)), cell]
    return bounds, best


@dataclass(frozen=True)
class Bounded:
    """The (quadruple, orientation) candidates with a positive bound, compact: ``row`` of the quadruple
    array, ``sign`` (0: ``s = +1``, 1: ``s = −1``), best ``cell`` and ``bound`` (float32, as the table)."""

    row: np.ndarray
    sign: np.ndarray
    cell: np.ndarray
    bound: np.ndarray


def positive_bounds(table: TripleTable, quads: np.ndarray, chunk: int = 100_000) -> Bounded:
    """:func:`quadruple_bounds` chunk by chunk, keeping only the candidates whose bound is positive (the
    others are proved to admit no closure), so no (Q, 2) array of all bounds is ever held."""
    parts = []
    for start in range(0, len(quads), chunk):
        qb, cell = quadruple_bounds(table, quads[start:start + chunk], chunk)
        r, s = np.nonzero(qb > 0)
        parts.append(((r + start).astype(np.int64), s.astype(np.int8), cell[r, s].astype(np.int8),
                      qb[r, s].astype(np.float32)))
    if not parts:
        return Bounded(np.zeros(0, np.int64), np.zeros(0, np.int8), np.zeros(0, np.int8), np.zeros(0, np.float32))
    return Bounded(*(np.concatenate(x) for x in zip(*parts)))


def sharper_bounds(ed: EdgeArrays, quads: np.ndarray, sign: np.ndarray, grid: int = 4) -> np.ndarray:
    """Bounds (Q,) of rank-sorted quadruples ``quads`` in orientation ``sign`` (0: ``s = +1``, 1: ``s = −1``)
    on a finer ``grid`` (the module docstring's proof with ``G = grid``), computed per quadruple — for the
    few candidates a search is about to solve, not for all of them."""
    maps = _cell_maps(grid)
    s = np.where(np.asarray(sign) == 0, 1, -1)
    acc = None
    for m in range(4):
        tri = quads[:, [k for k in range(4) if k != m]]
        af = affine_faces(ed, tri)
        blo, bhi = cell_boxes(ed.lo[tri], ed.hi[tri], grid)
        cells = blo.shape[1]
        rep = AffineFaces(*(np.repeat(x, cells, axis=0) for x in (af.D0, af.D1, af.N0, af.N1)))
        fb = face_bounds(rep, blo.reshape(-1, 3), bhi.reshape(-1, 3)).reshape(len(tri), cells, 2)
        v = fb[np.arange(len(tri)), :, np.where(s * (-1) ** m > 0, 0, 1)][:, maps[m]]
        acc = v if acc is None else np.minimum(acc, v)
    return acc.max(axis=1) if acc is not None else np.zeros(0)


def _cell_maps(grid: int) -> list[np.ndarray]:
    """For face ``m`` (finger m left out), the triple cell of every quadruple cell."""
    q = np.array([(a, b, c, d) for a in range(grid) for b in range(grid) for c in range(grid)
                  for d in range(grid)])
    maps = []
    for m in range(4):
        keep = q[:, [k for k in range(4) if k != m]]
        maps.append((keep[:, 0] * grid + keep[:, 1]) * grid + keep[:, 2])
    return maps


#: Offsets of the four fingers from their cell centres (fractions of a cell): two fingers on one edge in
#: one cell must not coincide, or the faces through both are flat and the start's ε is undefined.
_JITTER = np.array([-0.15, -0.05, 0.05, 0.15])


def cell_centre(ed: EdgeArrays, quads: np.ndarray, cell: np.ndarray, grid: int) -> np.ndarray:
    """Start fractions (Q, 4) in quadruple cell ``cell`` (Q,): its centre, fingers slightly apart."""
    digits = np.stack([(cell // grid ** (3 - k)) % grid for k in range(4)], axis=-1)
    lo, hi = ed.lo[quads], ed.hi[quads]
    return lo + (digits + 0.5 + _JITTER) / grid * (hi - lo)


def _triples(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Sorted rank triples of ``range(m)`` with at most one repeat (distinct ones first, in lexicographic
    order, then the pairs repeating their first, then their second rank), and whether each has a repeat."""
    if m < 2:
        return np.empty((0, 3), dtype=np.int64), np.empty(0, dtype=bool)
    r = np.arange(m)
    tri = np.argwhere((r[:, None, None] < r[None, :, None]) & (r[None, :, None] < r[None, None, :]))
    pair = np.argwhere(r[:, None] < r[None, :])
    rep = np.concatenate([pair[:, [0, 0, 1]], pair[:, [0, 1, 1]]])
    return np.concatenate([tri, rep]), np.r_[np.zeros(len(tri), bool), np.ones(len(rep), bool)]


def candidate_quadruples(ed: EdgeArrays, tol: float = 1e-12) -> tuple[np.ndarray, np.ndarray, int]:
    """The 4-multisets of usable edges (≥ 3 distinct) whose normals positively span the plane, as rows of
    ranks; the edge of each rank; and the number of 4-multisets of all edges (the search's candidates).

    Ranks order the usable edges by the angle of their normals (ties by edge index); each row lists its
    ranks in increasing order, i.e. its edges in increasing angle of their normals (ties by edge index), so that the
    directions test of :func:`models.closure.directions_can_close` — every cyclic gap between sorted
    angles below ``π − tol`` — reads directly off the row, and for a rank triple ``r0 ≤ r1 ≤ r2`` the
    admissible fourth ranks form one contiguous range: enumerated without testing the rest.
    """
    n = len(ed)
    total = (n * (n - 1) * (n - 2) * (n - 3)) // 24 + n * (n - 1) * (n - 2) // 2
    usable = np.flatnonzero(ed.usable)
    theta = np.arctan2(ed.n[usable, 1], ed.n[usable, 0])
    order = np.lexsort((usable, theta))
    ranked, th = usable[order], theta[order]
    tri, rep = _triples(len(ranked))
    if not len(tri):
        return np.empty((0, 4), dtype=np.int64), ranked, total
    t0, t1, t2 = th[tri[:, 0]], th[tri[:, 1]], th[tri[:, 2]]
    ok = (t1 - t0 < np.pi - tol) & (t2 - t1 < np.pi - tol)
    tri, rep, t0, t2 = tri[ok], rep[ok], t0[ok], t2[ok]
    lo3 = np.maximum(np.searchsorted(th, t0 + np.pi + tol, side="right"), tri[:, 2] + rep)
    hi3 = np.searchsorted(th, t2 + np.pi - tol, side="left")
    count = np.maximum(0, hi3 - lo3)
    rows = np.repeat(np.arange(len(tri)), count)
    offs = np.arange(len(rows)) - np.repeat(np.cumsum(count) - count, count)
    r = np.empty((len(rows), 4), dtype=np.int16 if len(ranked) < 2 ** 15 else np.int64)
    r[:, :3] = tri[rows]
    r[:, 3] = lo3[rows] + offs
    return r, ranked, total


def sorted_by_edge(edges, at, orientation: int):
    """Edges in increasing index with their fractions, and the orientation ``s`` carried over: the cofactor
    vector ``((−1)^m det(others_m))_m`` changes by the permutation's sign when the fingers are reordered."""
    edges, at = np.asarray(edges), np.asarray(at)
    perm = np.argsort(edges, kind="stable")
    inversions = sum(1 for i in range(4) for j in range(i + 1, 4) if perm[i] > perm[j])
    return tuple(int(e) for e in edges[perm]), at[perm], orientation * (-1) ** inversions

