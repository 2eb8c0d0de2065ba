"""The placement that needs the least friction: exact minima over an edge tuple's placements, their
bounds, and the best-first search on the shared driver (:mod:`optigrip.formulations.search`).

**Two contacts** (Nguyen's closed form over a pair of edges).  μ*(p1, p2) = tan max(θ1, θ2) depends only
on the direction of ``d = p2 − p1``.  The reachable ``d`` form the convex set ``K`` = the parallelogram
``S2 − S1`` of the two edge segments (cut by the disk ``|d| ≤ max_width`` for a jaw), so their directions
are one arc, whose ends are among ``K``'s corners and the edges' crossings with the circle.
``max(|ψ − ψ_n1|, |ψ − ψ_−n2|)`` is convex in the direction angle ψ and least at the bisector of ``n1`` and
``−n2``: clamped to the arc, that is the pair's exact minimum (the bound *and* the value); the same with
``−n1, n2`` covers fingers pushing apart across a notch of a concave part.

**Three or four contacts.**  Writing ``g_i = a_i fn_i``, the torques of the contact forces are linear in
``(fn, ft, g)`` with ``lo_i fn_i ≤ g_i ≤ hi_i fn_i`` (exact for ``fn_i > 0``), so "some placement of this
edge tuple has an internal force inside the cones at μ" is one LP; bisection on μ gives the tuple's exact
least μ (every contact takes μ, so an internal force with some contacts unloaded still closes for any
larger μ once two loaded contacts at distinct points remain: the realised grip is certified on its own).
The bound ranking the tuples is the force directions' gap: the cones must positively span the plane, so
``μ ≥ tan((Δ − π)/2)`` with ``Δ`` the largest angular gap between the tuple's inward normals.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, combinations_with_replacement

import numpy as np

from optigrip.formulations.forces.contacts import cross2
from optigrip.formulations.forces.lp import solve_lp

#: Bisection on a tuple's LP stops at this relative width.
TUPLE_RTOL = 1e-10
#: The largest μ a tuple's LP is tried at (tan of 89.99999°): a tuple needing more is treated as needing ∞.
MU_LIMIT = 1e7


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class Tuple:
    """Edge tuple ``edges`` with edge starts ``S``, vectors ``V`` (k×2), fraction boxes ``lo``/``hi``,
    inward normals ``N`` and unit tangents ``T``."""

    edges: tuple[int, ...]
    S: np.ndarray
    V: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    N: np.ndarray
    T: np.ndarray


def tuples(poly, k: int, margin: float, edges=None) -> list[Tuple]:
    """The candidate edge tuples (pairs of distinct edges; for 3–4 contacts multisets with two or more
    distinct edges), or the one tuple ``edges`` the problem fixes."""
    room = [e for e in range(poly.n) if poly.fraction_interval(e, margin) is not None]
    if edges is not None:
        combos = [tuple(edges)]
    elif k == 2:
        combos = list(combinations(room, 2))
    else:
        combos = [c for c in combinations_with_replacement(room, k) if len(set(c)) >= 2]
    out = []
    for c in combos:
        box = np.array([poly.fraction_interval(e, margin) for e in c], dtype=float)
        out.append(Tuple(tuple(int(e) for e in c), np.array([poly.edge_start(e) for e in c]),
                         np.array([poly.edge_vector(e) for e in c]), box[:, 0], box[:, 1],
                         np.array([poly.inward_normal(e) for e in c]), np.array([poly.edge_direction(e) for e in c])))
    return out


def gap_bound(tp: Tuple) -> float:
    """A lower bound on μ* of every placement of the tuple: the cones' force directions must positively
    span the plane (largest gap between the sorted normal angles below π + 2 atan μ)."""
    ang = np.sort(np.arctan2(tp.N[:, 1], tp.N[:, 0]))
    gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
    half = (gaps.max() - np.pi) / 2
    if half >= np.pi / 2 - 1e-15:
        return float("inf")
    return float(np.tan(max(half, 0.0)))


# --- two contacts: the closed form over a pair ---------------------------------------------------------
def _reach_points(tp: Tuple, max_width: float | None, scale: float) -> np.ndarray:
    """Points of ``K`` whose directions include the ends of its direction arc (origin removed)."""
    (s1, s2), (v1, v2) = tp.S, tp.V
    corners = np.array([s2 + b * v2 - s1 - a * v1 for a in (tp.lo[0], tp.hi[0]) for b in (tp.lo[1], tp.hi[1])])
    pts = [c for c in corners if max_width is None or np.linalg.norm(c) <= max_width]
    if max_width is not None:
        for i, j in combinations(range(4), 2):  # every side (and diagonal) of the parallelogram, circle crossings
            a, e = corners[i], corners[j] - corners[i]
            A, B, C = e @ e, 2 * a @ e, a @ a - max_width ** 2
            disc = B * B - 4 * A * C
            if A <= 0 or disc < 0:
                continue
            for t in ((-B - np.sqrt(disc)) / (2 * A), (-B + np.sqrt(disc)) / (2 * A)):
                if 0.0 <= t <= 1.0:
                    pts.append(a + t * e)
    pts = np.array(pts).reshape(-1, 2)
    return pts[np.linalg.norm(pts, axis=1) > 1e-12 * scale]


def pair_minimum(tp: Tuple, max_width: float | None, scale: float) -> tuple[float, np.ndarray | None]:
    """``(μ, u)``: the least μ* over the pair's placements and the unit direction ``p2 − p1`` attaining it
    (``inf, None`` when none closes)."""
    pts = _reach_points(tp, max_width, scale)
    if not len(pts):
        return float("inf"), None
    unit = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    ref_v = unit.sum(0)
    if np.linalg.norm(ref_v) < 1e-12:
        return float("inf"), None
    ref = np.arctan2(ref_v[1], ref_v[0])
    psi = _wrap(np.arctan2(pts[:, 1], pts[:, 0]) - ref)
    lo, hi = psi.min(), psi.max()
    found = (float("inf"), None)
    for sense in (1.0, -1.0):  # squeeze along d, or push apart across a notch (d inside the cones of −n)
        pa = float(_wrap(np.arctan2(sense * tp.N[0, 1], sense * tp.N[0, 0]) - ref))
        pb = float(_wrap(np.arctan2(-sense * tp.N[1, 1], -sense * tp.N[1, 0]) - ref))
        if abs(pa - pb) >= np.pi:
            continue
        best = float(np.clip(0.5 * (pa + pb), lo, hi))
        theta = max(abs(best - pa), abs(best - pb))
        if theta < np.pi / 2 and np.tan(theta) < found[0]:
            found = (float(np.tan(theta)), np.array([np.cos(best + ref), np.sin(best + ref)]))
    return found


def realise_pair(tp: Tuple, u: np.ndarray, max_width: float | None, scale: float) -> np.ndarray | None:
    """Fractions ``(a1, a2)`` with ``p2 − p1`` along ``u`` (within round-off), as central in their boxes as
    the direction allows (LP: maximise the slack ζ)."""
    (s1, s2), (v1, v2) = tp.S, tp.V
    d0 = s2 - s1
    w = np.maximum(tp.hi - tp.lo, 0.0)
    L = scale
    tol = 1e-11 * L
    # variables (a1, a2, ζ); d = d0 − a1 v1 + a2 v2
    rows = [[-cross2(u, v1), cross2(u, v2), 0.0],            # cross(u, d) ≈ 0
            [-u @ v1, u @ v2, -L],                            # u·d ≥ ζ L
            [1.0, 0.0, -w[0]], [1.0, 0.0, w[0]], [0.0, 1.0, -w[1]], [0.0, 1.0, w[1]]]
    c0 = cross2(u, d0)
    lo = [-c0 - tol, -u @ d0, tp.lo[0], -np.inf, tp.lo[1], -np.inf]
    hi = [-c0 + tol, np.inf, np.inf, tp.hi[0], np.inf, tp.hi[1]]
    if max_width is not None:
        rows.append([-u @ v1, u @ v2, 0.0])
        lo.append(-np.inf)
        hi.append(max_width - u @ d0)
    res = solve_lp([0.0, 0.0, -1.0], np.array(rows), lo, hi, [tp.lo[0], tp.lo[1], 0.0], [tp.hi[0], tp.hi[1], 0.5])
    if res.status != "optimal":
        return None
    return np.clip(res.x[:2], tp.lo, tp.hi)


# --- three or four contacts: the tuple's LP --------------------------------------------------------------
def _tuple_lp(tp: Tuple, center, mu: float, lam: float):
    """Feasibility LP at ``mu`` over ``(fn, ft, g)``: equilibrium, ``Σ fn = 1``, cones, placement rows."""
    k = len(tp.edges)
    A, lo, hi = [], [], []

    def row(fn, ft, g, a, b):
        A.append(np.r_[fn, ft, g])
        lo.append(a)
        hi.append(b)
    R = tp.S - np.asarray(center, float)
    row(tp.N[:, 0], tp.T[:, 0], np.zeros(k), 0.0, 0.0)
    row(tp.N[:, 1], tp.T[:, 1], np.zeros(k), 0.0, 0.0)
    row(lam * cross2(R, tp.N), lam * cross2(R, tp.T), lam * cross2(tp.V, tp.N), 0.0, 0.0)
    row(np.ones(k), np.zeros(k), np.zeros(k), 1.0, 1.0)
    for i in range(k):
        e = np.eye(k)[i]
        row(-mu * e, e, 0 * e, -np.inf, 0.0)
        row(-mu * e, -e, 0 * e, -np.inf, 0.0)
        row(-tp.hi[i] * e, 0 * e, e, -np.inf, 0.0)
        row(tp.lo[i] * e, 0 * e, -e, -np.inf, 0.0)
    n = 3 * k
    return solve_lp(np.zeros(n), np.array(A), lo, hi, np.r_[np.zeros(k), np.full(2 * k, -np.inf)],
                    np.r_[np.ones(k), np.full(2 * k, np.inf)])


def tuple_minimum(tp: Tuple, center, lam: float, bound: float, rtol: float = TUPLE_RTOL):
    """``(μ, x, steps)``: the tuple's least μ by bisection on its LP (``x`` = ``[fn, ft, g]`` feasible at
    ``μ``), or ``(inf, None, steps)`` when no μ up to :data:`MU_LIMIT` admits an internal force."""
    top = _tuple_lp(tp, center, MU_LIMIT, lam)
    if top.status != "optimal":
        return float("inf"), None, 1
    lo = max(bound, 0.0) if np.isfinite(bound) else 0.0
    first = _tuple_lp(tp, center, lo, lam)
    if first.status == "optimal":
        return lo, first.x, 2
    k = len(tp.edges)
    fn, ft = top.x[:k], top.x[k:2 * k]
    loaded = fn > 1e-12
    hi = float(np.max(np.abs(ft[loaded]) / fn[loaded])) * (1 + 1e-9) if loaded.any() else MU_LIMIT
    best = _tuple_lp(tp, center, hi, lam)
    if best.status != "optimal":
        hi, best = MU_LIMIT, top
    steps = 3
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        res = _tuple_lp(tp, center, mid, lam)
        steps += 1
        if res.status == "optimal":
            hi, best = mid, res
        else:
            lo = mid
    return hi, best.x, steps


def placement_of(tp: Tuple, x: np.ndarray) -> np.ndarray:
    """The fractions of an LP point ``[fn, ft, g]`` (``g/fn``; the box's middle for an unloaded contact)."""
    k = len(tp.edges)
    fn, g = x[:k], x[2 * k:]
    mid = 0.5 * (tp.lo + tp.hi)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(fn > 1e-9, g / np.where(fn > 1e-9, fn, 1.0), mid)
    return np.clip(a, tp.lo, tp.hi)
