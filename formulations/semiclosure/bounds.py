"""Lower bounds of the semiclosure game value for whole edge quadruples, vectorised over quadruples.

Every bound here is a *dual certificate*: a point ``(p, alpha, beta)`` with ``alpha, beta >= 0``.
For fingers with unit directions ``d_i`` and torques ``tau_i`` anywhere in ``[lo_i, hi_i]`` let
``r_i = d_i . p - alpha lo_i + beta hi_i`` and ``g = max_i r_i^+`` (total force) or ``g = sum_i r_i^+``
(largest force).  Then every grip of the quadruple has ``F >= |p| / g`` (:func:`witness_value`).

Proof (weak duality).  ``F(tau) = max_{|f| = 1} LP_tau(f)`` with ``LP_tau(f) = min {sum x  (or max x) :
sum x_i d_i = -f, sum x_i tau_i = 0, x >= 0}``.  Take ``f = -p / |p|`` and any feasible ``x``.  Since
``x >= 0`` and ``lo <= tau <= hi``, ``sum x_i lo_i <= 0 <= sum x_i hi_i``, so
``|p| = -f . p = sum x_i d_i . p <= sum x_i (d_i . p - alpha lo_i + beta hi_i) <= sum x_i r_i^+``, which is
``<= (sum x) max_i r_i^+`` and ``<= (max x) sum_i r_i^+``.  Hence ``LP_tau(f) >= |p| / g`` for every
``tau`` in the box, flat grips (fingers through G) and strict-closure grips alike.

* :func:`f0`: ``alpha = beta = 0`` (the torque row dropped, docs/theory.md §3): for the total force the best ``p``
  is along the bisector of the largest gap between consecutive normals, ``F0 = sec(gap / 2)``.  For the
  largest force ``F0 = 1 / min_u sum_j (d_j . u)^+`` over unit ``u``; on an arc of ``u`` where the set
  ``S`` of positive ``d_j . u`` is fixed the sum is ``|s_S| cos(angle(u, s_S))`` with ``|angle| < pi/2``,
  concave, so the minimum lies at an arc end, where ``u`` is perpendicular to some ``d_j``: eight
  candidates ``u = +-d_j^perp``.  Exact (the true ``max_p |p| / g`` at ``alpha = beta = 0``).
* :func:`box_bound`: the best ``(p, alpha, beta)`` over the vertices of the polyhedron
  ``{g <= 1, alpha, beta >= 0}`` (``max |p|`` of a pointed polyhedron, convex, sits at a vertex):
  15 linear systems for the total force, 68 for the largest (active rows ``sum_{i in P} r_i = 1``,
  ``r_j = 0`` for ``j`` in ``Z``, ``alpha = 0`` / ``beta = 0``).  Torque-aware: it sees that a finger whose
  torque cannot change sign must be balanced by another.
* :func:`closure_possible`: not a dual point but the sign test's necessary condition, vectorised: a
  strict-closure grip in orientation ``s`` needs every ``s D_m`` (linear in the torques) positive somewhere
  in the box.  A quadruple failing it in both orientations has only flat or mixed grips, whose value is
  ``F0`` of three or four fingers at G's projections (docs/theory.md §3): never below the best flat grip.
* :func:`cell_bound`: the box split into ``k`` parts per finger (in the fractions); the quadruple's bound
  is the minimum over cells of their box bounds (each cell's grips obey its own bound).

Values are scale-free (torques may be in any unit, the same for every finger).
"""
from __future__ import annotations

from itertools import combinations, product

import numpy as np

OBJECTIVES = ("total", "max")


def witness_value(d, lo, hi, w, objective: str) -> np.ndarray:
    """``|p| / g`` of witnesses ``w = (p_x, p_y, alpha, beta)`` (shape ``(..., 4)``) for fingers ``d``
    (``(..., k, 2)``) with torque boxes ``lo, hi`` (``(..., k)``); ``inf`` where ``g <= 0 < |p|``."""
    p, a, b = w[..., None, :2], np.maximum(w[..., 2], 0.0)[..., None], np.maximum(w[..., 3], 0.0)[..., None]
    r = np.sum(d * p, axis=-1) - a * lo + b * hi
    rp = np.maximum(r, 0.0)
    g = rp.max(axis=-1) if objective == "total" else rp.sum(axis=-1)
    norm = np.linalg.norm(w[..., :2], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(g > 1e-14 * np.maximum(norm, 1e-300), norm / np.where(g > 0, g, 1.0), np.inf)
    return np.where(norm > 0, out, 0.0)


def f0(d, objective: str) -> tuple[np.ndarray, np.ndarray]:
    """``(F0, witness)`` of finger directions ``d`` (``(M, k, 2)``): the torque-free bound (exact)."""
    M, k = d.shape[:2]
    if objective == "total":
        ang = np.sort(np.arctan2(d[..., 1], d[..., 0]), axis=1)
        gaps = np.diff(np.c_[ang, ang[:, :1] + 2 * np.pi], axis=1)
        j = np.argmax(gaps, axis=1)
        gap = gaps[np.arange(M), j]
        mid = ang[np.arange(M), j] + 0.5 * gap
        u = np.c_[np.cos(mid), np.sin(mid)]
    else:
        # d_j . perp(d_i) = cross(d_i, d_j): the sums at u = +-perp(d_i) from one cross-product table
        C = d[:, :, None, 0] * d[:, None, :, 1] - d[:, :, None, 1] * d[:, None, :, 0]
        g = np.concatenate([np.maximum(C, 0.0).sum(axis=2), np.maximum(-C, 0.0).sum(axis=2)], axis=1)
        j = np.argmin(g, axis=1)
        i, sign = j % k, np.where(j < k, 1.0, -1.0)
        di = d[np.arange(M), i]
        u = sign[:, None] * np.c_[-di[:, 1], di[:, 0]]
        gmin = g[np.arange(M), j]
        with np.errstate(divide="ignore"):
            return np.where(gmin > 1e-14, 1.0 / np.maximum(gmin, 1e-300), np.inf), np.c_[u, np.zeros((M, 2))]
    w = np.c_[u, np.zeros((M, 2))]
    zeros = np.zeros((M, k))
    return witness_value(d, zeros, zeros, w, objective), w


def _systems(objective: str) -> tuple[np.ndarray, np.ndarray]:
    """Selection matrices ``S`` (systems x 4 x 6) over the base rows ``(r_1..r_4, alpha, beta)`` and
    right-hand sides (systems x 4) of the candidate vertices."""
    S, rhs = [], []
    if objective == "total":
        for rows in combinations(range(6), 4):
            m = np.zeros((4, 6))
            m[np.arange(4), rows] = 1.0
            S.append(m)
            rhs.append([1.0 if r < 4 else 0.0 for r in rows])
    else:
        for n_ab in (0, 1, 2):
            for ab in combinations((4, 5), n_ab):
                for Z in combinations(range(4), 3 - n_ab):
                    rest = [i for i in range(4) if i not in Z]
                    for size in range(1, len(rest) + 1):
                        for P in combinations(rest, size):
                            m = np.zeros((4, 6))
                            m[0, list(P)] = 1.0
                            for row, z in enumerate(list(Z) + list(ab), start=1):
                                m[row, z] = 1.0
                            S.append(m)
                            rhs.append([1.0, 0.0, 0.0, 0.0])
    return np.array(S), np.array(rhs)


_SYSTEMS = {obj: _systems(obj) for obj in OBJECTIVES}


def box_bound(d, lo, hi, objective: str, chunk: int = 20000) -> tuple[np.ndarray, np.ndarray]:
    """``(bound, witness)`` for four fingers ``d`` (``(M, 4, 2)``) with torque boxes ``[lo, hi]``
    (``(M, 4)``): the best dual certificate over the candidate vertices (see the module docstring)."""
    S, rhs = _SYSTEMS[objective]
    M = len(d)
    best = np.zeros(M)
    wit = np.zeros((M, 4))
    for s in range(0, M, chunk):
        sl = slice(s, min(s + chunk, M))
        dd, ll, hh = d[sl], lo[sl], hi[sl]
        m = len(dd)
        base = np.zeros((m, 6, 4))
        base[:, :4, :2] = dd
        base[:, :4, 2] = -ll
        base[:, :4, 3] = hh
        base[:, 4, 2] = 1.0
        base[:, 5, 3] = 1.0
        A = np.matmul(S[None], base[:, None])  # (m, systems, 4, 4); matmul beats einsum here
        det = np.linalg.det(A)
        ok = np.abs(det) > 1e-12
        A[~ok] = np.eye(4)
        x = np.linalg.solve(A, np.broadcast_to(rhs, (m, len(S), 4))[..., None])[..., 0]
        x[~ok] = 0.0
        x[..., 2:] = np.maximum(x[..., 2:], 0.0)  # alpha, beta >= 0 keeps every point a valid certificate
        val = witness_value(dd[:, None], ll[:, None], hh[:, None], x, objective)
        j = np.argmax(val, axis=1)
        best[sl] = val[np.arange(m), j]
        wit[sl] = x[np.arange(m), j]
    return best, wit


def torque_cofactors(d) -> np.ndarray:
    """``C`` (``(M, 4, 4)``) with ``(-1)^m det(others_m) = sum_k C[:, m, k] tau_k`` for unit wrenches
    ``(d_k, tau_k)``, ``d`` ``(M, 4, 2)``: the determinants expanded along the torque row."""
    C = np.zeros(d.shape[:1] + (4, 4))
    for m in range(4):
        idx = [k for k in range(4) if k != m]
        for pos, k in enumerate(idx):
            i, j = d[:, idx[(pos + 1) % 3]], d[:, idx[(pos + 2) % 3]]
            C[:, m, k] = (-1) ** m * (i[:, 0] * j[:, 1] - i[:, 1] * j[:, 0])
    return C


def closure_possible(d, lo, hi) -> np.ndarray:
    """``(M, 2)`` booleans, orientations ``s = +1, -1``: ``False`` proves that no torques in the box
    ``[lo, hi]`` (``(M, 4)``) put the fingers ``d`` in strict closure with orientation ``s``.  The maximum
    of the linear ``s D_m`` over the box is at a corner, in closed form; a maximum within rounding of 0
    counts as possible (the exact tests downstream decide)."""
    C = torque_cofactors(d)
    lo, hi = lo[:, None, :], hi[:, None, :]
    scale = (np.abs(C) * np.maximum(np.abs(lo), np.abs(hi))).sum(axis=2)
    out = []
    for s in (1.0, -1.0):
        top = np.maximum(s * C * lo, s * C * hi).sum(axis=2)  # (M, 4): max of s D_m over the box
        out.append(np.all(top >= -1e-12 * scale, axis=1))
    return np.stack(out, axis=1)


def cells(k: int) -> np.ndarray:
    """Cell index tuples ``(c_1..c_4)`` of a ``k``-per-finger split, ``(k^4, 4)``."""
    return np.array(list(product(range(k), repeat=4)), dtype=int)


def cell_boxes(tau0, tau1, flo, fhi, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Torque boxes of the ``k^4`` cells: finger ``i``'s fractions ``[flo, fhi]`` cut into ``k`` equal
    parts; inputs ``(M, 4)``, outputs ``(M, k^4, 4)`` (torque ``tau0 + at * tau1``)."""
    c = cells(k)[None]  # (1, C, 4)
    width = (fhi - flo)[:, None, :] / k
    a0 = flo[:, None, :] + c * width
    a1 = a0 + width
    t0 = tau0[:, None, :] + a0 * tau1[:, None, :]
    t1 = tau0[:, None, :] + a1 * tau1[:, None, :]
    return np.minimum(t0, t1), np.maximum(t0, t1)


def cell_bound(d, tau0, tau1, flo, fhi, objective: str, k: int = 2, whole=None) -> tuple[np.ndarray, np.ndarray]:
    """``(bound, witnesses)``: the minimum over the ``k^4`` cells of each cell's box bound, and the
    witness of every cell (``(M, k^4, 4)``).  ``whole``: the whole box's :func:`box_bound` if the caller
    has it already (it is recomputed otherwise)."""
    lo, hi = cell_boxes(tau0, tau1, flo, fhi, k)
    M, C = lo.shape[:2]
    dd = np.repeat(d[:, None], C, axis=1).reshape(M * C, 4, 2)
    val, wit = box_bound(dd, lo.reshape(M * C, 4), hi.reshape(M * C, 4), objective)
    val, wit = val.reshape(M, C), wit.reshape(M, C, 4)
    # the whole box's certificate holds in every cell: where the vertex enumeration of a cell is weaker
    # (a polyhedron unbounded in p, where the true bound is infinite), keep the whole box's
    if whole is None:
        a, b = tau0 + flo * tau1, tau0 + fhi * tau1
        whole = box_bound(d, np.minimum(a, b), np.maximum(a, b), objective)
    whole, w_whole = whole
    weaker = val < whole[:, None]
    val = np.where(weaker, whole[:, None], val)
    wit = np.where(weaker[..., None], w_whole[:, None, :], wit)
    return val.min(axis=1), wit


def _det3(a, b, c) -> np.ndarray:
    return (a[..., 0] * (b[..., 1] * c[..., 2] - b[..., 2] * c[..., 1])
            - a[..., 1] * (b[..., 0] * c[..., 2] - b[..., 2] * c[..., 0])
            + a[..., 2] * (b[..., 0] * c[..., 1] - b[..., 1] * c[..., 0]))


def game_values(d, tau, objective: str) -> np.ndarray:
    """The docs/theory.md §3 game value of strict-closure grips, vectorised: ``d`` ``(..., 4, 2)``, torques
    ``tau`` ``(..., 4)``; ``inf`` where neither orientation is in strict closure.  Used only to seed an
    incumbent that a solve then confirms (every value here is achieved by the grip it was computed at)."""
    w = np.concatenate([d, tau[..., None]], axis=-1)
    W = [w[..., i, :] for i in range(4)]
    dets = np.stack([(-1) ** m * _det3(*[W[k] for k in range(4) if k != m]) for m in range(4)], axis=-1)
    s = np.sign(dets[..., :1])
    den = s * dets
    closed = np.all(den > 0, axis=-1)
    if objective == "total":
        nums = []
        for m in range(4):
            a, b, c = (W[k] for k in range(4) if k != m)
            nums.append(np.linalg.norm(np.cross(b - a, c - a)[..., :2], axis=-1) / np.where(closed, den[..., m], 1.0))
        val = np.max(np.stack(nums, axis=-1), axis=-1)
    else:
        val = np.zeros(closed.shape)
        for i, j in combinations(range(4), 2):
            num = np.linalg.norm(np.cross(W[i], W[j])[..., :2], axis=-1)
            for m in (k for k in range(4) if k not in (i, j)):
                val = np.maximum(val, num / np.where(closed, den[..., m], 1.0))
    return np.where(closed, val, np.inf)


def grid_best(d, tau0, tau1, flo, fhi, objective: str, k: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """``(value, fractions)``: the best grid grip per quadruple (cell centres of a ``k``-per-finger
    split of the fractions), an achieved value and its fractions (``inf`` if none is in closure)."""
    c = (cells(k) + 0.5) / k  # (C, 4) in [0, 1]
    at = flo[:, None, :] + c[None] * (fhi - flo)[:, None, :]
    tau = tau0[:, None, :] + at * tau1[:, None, :]
    val = game_values(np.repeat(d[:, None], len(c), axis=1), tau, objective)
    j = np.argmin(val, axis=1)
    return val[np.arange(len(d)), j], at[np.arange(len(d)), j]
