"""Rigorous upper bounds on the Ferrari–Canny ε of four frictionless fingers on edges, per edge triple
and per cell of fractions, vectorised over all triples and quadruples of a polygon's edges.

Notation (SPEC §3): finger ``k`` on edge ``e_k`` pushes along the unit inward normal ``d_k`` with torque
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
from itertools import combinations

import numpy as np

#: Relative slack added to every bound to cover floating-point rounding of the affine maps.
ROUND = 1e-12


@dataclass(frozen=True)
class EdgeData:
    """Per-edge numbers of a polygon search: directions ``d`` (n, 2), torque lines and fraction boxes."""

    d: np.ndarray
    tau0: np.ndarray
    tau1: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    torque_weight: float

    @classmethod
    def from_polygon(cls, poly, center, margin: float, torque_weight: float) -> EdgeData:
        n = poly.n
        d = np.array([poly.inward_normal(e) for e in range(n)])
        tl = np.array([poly.torque_line(e, center) for e in range(n)])
        box = [poly.fraction_interval(e, margin) for e in range(n)]
        lo = np.array([b[0] if b else np.nan for b in box])
        hi = np.array([b[1] if b else np.nan for b in box])
        return cls(d, tl[:, 0], tl[:, 1], lo, hi, float(torque_weight))

    @property
    def n(self) -> int:
        return len(self.d)

    @property
    def usable(self) -> np.ndarray:
        """Edges with room for a finger (a fraction box)."""
        return np.isfinite(self.lo)


def _cross2(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def wrenches(ed: EdgeData, edges: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Wrenches (..., k, 3) of fingers on ``edges`` (..., k) at fractions ``at`` (..., k)."""
    tau = ed.tau0[edges] + at * ed.tau1[edges]
    return np.concatenate([ed.d[edges], (ed.torque_weight * tau)[..., None]], axis=-1)


def face_values(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(D, n)`` of the face through wrenches ``w[..., 0:3, :]``: its det and normal."""
    a, b, c = w[..., 0, :], w[..., 1, :], w[..., 2, :]
    n = np.cross(b - a, c - a)
    return np.einsum("...i,...i", n, a), n


def epsilon(ed: EdgeData, edges: np.ndarray, at: np.ndarray, orientation=None) -> np.ndarray:
    """Exact ε of quadruples (..., 4) at fractions (..., 4): ``max(0, max_s min_m s(−1)^m D_m/‖n_m‖)``.

    With ``orientation`` (an int or array) the signed value ``min_m s(−1)^m D_m/‖n_m‖`` of that
    orientation alone (negative outside closure), e.g. an NLP start's epigraph value.
    """
    w = wrenches(ed, edges, at)
    r = []
    for m in range(4):
        D, n = face_values(w[..., [k for k in range(4) if k != m], :])
        with np.errstate(divide="ignore", invalid="ignore"):
            r.append((-1) ** m * D / np.linalg.norm(n, axis=-1))
    r = np.nan_to_num(np.stack(r, axis=-1), nan=-np.inf)
    if orientation is not None:
        return np.min(np.asarray(orientation)[..., None] * r, axis=-1)
    return np.maximum(0.0, np.maximum(r.min(axis=-1), (-r).min(axis=-1)))


@dataclass(frozen=True)
class AffineFaces:
    """``D(a) = D0 + D1·a`` and ``n(a) = N0 + N1 a`` for a set of edge triples (T rows)."""

    D0: np.ndarray  # (T,)
    D1: np.ndarray  # (T, 3)
    N0: np.ndarray  # (T, 3)
    N1: np.ndarray  # (T, 3 comps, 3 fractions)


def affine_faces(ed: EdgeData, triples: np.ndarray) -> AffineFaces:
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
    """Face bounds per sorted edge triple, per sign ``σ``, per cell; computed lazily for the triples asked."""

    def __init__(self, ed: EdgeData, grid: int = 2):
        self.ed, self.grid = ed, grid
        n = ed.n
        self._index = np.full((n, n, n), -1, dtype=np.int64)
        self._rows: list[np.ndarray] = []
        self._count = 0

    def ids(self, triples: np.ndarray) -> np.ndarray:
        """Row ids of ``triples`` (T, 3) sorted edge triples, computing the rows not yet in the table."""
        ix = self._index[triples[:, 0], triples[:, 1], triples[:, 2]]
        new = ix < 0
        if new.any():
            uniq = np.unique(triples[new], axis=0)
            self._rows.append(self._compute(uniq))
            self._index[uniq[:, 0], uniq[:, 1], uniq[:, 2]] = self._count + np.arange(len(uniq))
            self._count += len(uniq)
            ix = self._index[triples[:, 0], triples[:, 1], triples[:, 2]]
        return ix

    @property
    def table(self) -> np.ndarray:
        """(rows, 2 signs, grid³ cells)."""
        if len(self._rows) > 1:
            self._rows = [np.concatenate(self._rows)]
        return self._rows[0]

    def _compute(self, triples: np.ndarray) -> np.ndarray:
        ed = self.ed
        af = affine_faces(ed, triples)
        blo, bhi = cell_boxes(ed.lo[triples], ed.hi[triples], self.grid)
        cells = blo.shape[1]
        out = np.empty((len(triples), 2, cells))
        rep = AffineFaces(*(np.repeat(x, cells, axis=0) for x in (af.D0, af.D1, af.N0, af.N1)))
        fb = face_bounds(rep, blo.reshape(-1, 3), bhi.reshape(-1, 3)).reshape(len(triples), cells, 2)
        out[:] = fb.transpose(0, 2, 1)
        return out


def _cell_maps(grid: int) -> list[np.ndarray]:
    """For face ``m`` (finger m left out), the triple cell of every quadruple cell."""
    q = np.array([(a, b, c, d) for a in range(grid) for b in range(grid) for c in range(grid)
                  for d in range(grid)])
    maps = []
    for m in range(4):
        keep = q[:, [k for k in range(4) if k != m]]
        maps.append((keep[:, 0] * grid + keep[:, 1]) * grid + keep[:, 2])
    return maps


def quadruple_bounds(table: TripleTable, quads: np.ndarray, chunk: int = 100_000
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (Q, 2) per orientation ``s = +1, −1`` of sorted edge quadruples, and the best cell (Q, 2)."""
    maps = _cell_maps(table.grid)
    faces = [[k for k in range(4) if k != m] for m in range(4)]
    ids = [table.ids(quads[:, f]) for f in faces]
    tab = table.table
    bounds = np.empty((len(quads), 2))
    best = np.empty((len(quads), 2), dtype=np.int64)
    for start in range(0, len(quads), chunk):
        sl = slice(start, start + chunk)
        for si, s in enumerate((1, -1)):
            acc = None
            for m in range(4):
                sig = 0 if s * (-1) ** m > 0 else 1
                v = tab[ids[m][sl], sig][:, maps[m]]
                acc = v if acc is None else np.minimum(acc, v)
            best[sl, si] = acc.argmax(axis=1)
            bounds[sl, si] = acc[np.arange(len(acc)), best[sl, si]]
    return bounds, best


def cell_centre(ed: EdgeData, quads: np.ndarray, cell: np.ndarray, grid: int) -> np.ndarray:
    """Centre fractions (Q, 4) of quadruple cell ``cell`` (Q,)."""
    digits = np.stack([(cell // grid ** (3 - k)) % grid for k in range(4)], axis=-1)
    lo, hi = ed.lo[quads], ed.hi[quads]
    return lo + (digits + 0.5) / grid * (hi - lo)


def quadruples(n: int) -> np.ndarray:
    """All sorted 4-multisets of ``range(n)`` with ≥ 3 distinct entries (the order of
    :func:`models.closure.multisets`)."""
    if n < 3:
        return np.empty((0, 4), dtype=np.int64)
    four = np.fromiter((x for c in combinations(range(n), 4) for x in c), dtype=np.int64).reshape(-1, 4)
    tri = np.fromiter((x for c in combinations(range(n), 3) for x in c), dtype=np.int64).reshape(-1, 3)
    reps = [tri[:, [0, 0, 1, 2]], tri[:, [0, 1, 1, 2]], tri[:, [0, 1, 2, 2]]]
    allq = np.concatenate([four, *reps])
    order = np.lexsort(allq.T[::-1])
    return allq[order]


def directions_close(ed: EdgeData, quads: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    """Vectorised :func:`models.closure.directions_can_close`: the four normals positively span."""
    ang = np.sort(np.arctan2(ed.d[quads, 1], ed.d[quads, 0]), axis=1)
    gaps = np.diff(np.concatenate([ang, ang[:, :1] + 2 * np.pi], axis=1), axis=1)
    return gaps.max(axis=1) < np.pi - tol
