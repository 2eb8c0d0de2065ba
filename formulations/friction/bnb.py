"""Branch and bound over fraction boxes, vectorised over every candidate edge tuple at once.

A node is one candidate (edge tuple) and a box of fractions.  Its **upper bound** is rigorous: for any
fractions ``a`` in the box and any direction ``u``, ``ε(a) ≤ h_a(u)/‖u‖`` (the inscribed ball lies in the
half-space of ``u``), and :func:`~optigrip.formulations.friction.geometry.box_support` gives the exact
maximum of ``h_a(u)`` over the box; the node's bound is the minimum of that over the candidate normals at
the box centre (which contain the nearest facet's normal there, so the bound tightens as boxes shrink).
For two contacts with a jaw limit, a box whose contacts cannot come within ``max_width`` (segment
distance) is infeasible.  That first-order bound overestimates by O(box width) at a max–min optimum, so
nodes it keeps above the pruning threshold are bounded again by the second-order bound of
:mod:`.second_order` (normals that move with the grip, exact to O(width²) at stable facets), and the
smaller of the two counts.  Its **lower bound** is the exact ε at the box centre (when the centre is
feasible).  A node is discarded only when its upper bound is at most the incumbent (times ``1 + rtol``),
so the maximum of the upper bounds of the discarded and remaining nodes bounds every grip of every
candidate: that is the proof that nothing discarded can win.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from optigrip.formulations.friction.geometry import (
    Grip,
    box_support,
    cross2,
    epsilon_batch,
    epsilon_from,
    normals,
    segment_distance_min,
    support_ratio,
)
from optigrip.formulations.friction.second_order import AffineRows, affine_rows, box_bound
from optigrip.models.polygon import Polygon


@dataclass(frozen=True)
class Batch:
    """Candidates of one shape (same contact count and wrenches per contact), stacked on axis 0."""

    edges: np.ndarray  # C×k edge indices
    quality: str
    max_width: float | None
    D: np.ndarray
    Z0: np.ndarray
    Z1: np.ndarray
    LO: np.ndarray
    HI: np.ndarray
    S: np.ndarray  # C×k×2 edge starts
    V: np.ndarray  # C×k×2 edge vectors
    per: int
    owner: np.ndarray
    rows: AffineRows | None = None  # the affine rows of the second-order bound (:mod:`.second_order`)


def make_batch(poly: Polygon, center, edges, lo, hi, mu: float, torque_weight: float, quality: str,
               max_width: float | None = None) -> Batch:
    """Stack the candidates ``edges`` (C×k) with fraction boxes ``lo``/``hi`` (C×k) — the same numbers as
    :func:`~optigrip.formulations.friction.geometry.make_grip`, vectorised."""
    E = np.asarray(edges, dtype=int)
    nrm = np.array([poly.inward_normal(e) for e in range(poly.n)])[E]
    tan = np.array([poly.edge_direction(e) for e in range(poly.n)])[E]
    S = poly.vertices[E]
    V = np.array([poly.edge_vector(e) for e in range(poly.n)])[E]
    signs = (1.0, -1.0) if mu > 0 else (0.0,)
    D = np.stack([nrm + s * mu * tan for s in signs], axis=2)  # C×k×per×2
    rel = (S - np.asarray(center, dtype=float))[:, :, None, :]
    Z0 = torque_weight * cross2(rel, D)
    Z1 = torque_weight * cross2(V[:, :, None, :], D)
    C, k, per = D.shape[:3]
    D, Z0, Z1 = D.reshape(C, k * per, 2), Z0.reshape(C, k * per), Z1.reshape(C, k * per)
    owner = np.repeat(np.arange(k), per)
    return Batch(E, quality, max_width, D, Z0, Z1, np.asarray(lo, dtype=float).reshape(C, k),
                 np.asarray(hi, dtype=float).reshape(C, k), S, V, per, owner,
                 affine_rows(D, Z0, Z1, owner, quality, per))


def evaluate(b: Batch, cid: np.ndarray, lo: np.ndarray, hi: np.ndarray,
             level: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) bounds of the nodes ``(cid, [lo, hi])``; −inf marks infeasible.  With ``level`` (the
    pruning threshold, one or one per node), nodes the first-order bound keeps above it are bounded again by the second-order
    bound of :mod:`.second_order` (the smaller of two rigorous bounds is rigorous)."""
    c = 0.5 * (lo + hi)
    D, Z0, Z1 = b.D[cid], b.Z0[cid], b.Z1[cid]
    W = np.concatenate([D, (Z0 + Z1 * c[:, b.owner])[..., None]], axis=-1)
    U = normals(W, b.quality, b.per)
    lb = epsilon_from(W, U, b.quality, b.per)
    ub = support_ratio(box_support(D, Z0, Z1, b.owner, lo, hi, U, b.quality, b.per), U).min(-1)
    flat = np.flatnonzero(np.isinf(ub))
    if len(flat):
        # every candidate normal at the centre is null (μ = 0: contacts on one edge at one fraction, or all
        # forces parallel): any direction bounds ε, so take the normals at an asymmetric point of the same
        # box, the opposite of the mean force and the axes
        f = (0.5 + 0.6180339887 * np.arange(lo.shape[1])) % 1.0
        a = lo[flat] + f * (hi[flat] - lo[flat])
        W2 = np.concatenate([D[flat], (Z0[flat] + Z1[flat] * a[:, b.owner])[..., None]], axis=-1)
        away = np.concatenate([-D[flat].mean(1), np.zeros((len(flat), 1))], axis=-1)[:, None, :]
        axes = np.broadcast_to(np.r_[np.eye(3), -np.eye(3)], (len(flat), 6, 3))
        U2 = np.concatenate([normals(W2, b.quality, b.per), away, axes], axis=1)
        ub[flat] = support_ratio(box_support(D[flat], Z0[flat], Z1[flat], b.owner, lo[flat], hi[flat], U2,
                                             b.quality, b.per), U2).min(-1)
    if b.max_width is not None:
        S, V = b.S[cid], b.V[cid]
        p = S + c[..., None] * V
        lb = np.where(np.linalg.norm(p[:, 0] - p[:, 1], axis=-1) <= b.max_width, lb, -np.inf)
        s1, s2 = S[:, 0] + lo[:, :1] * V[:, 0], S[:, 1] + lo[:, 1:2] * V[:, 1]
        v1, v2 = (hi - lo)[:, :1] * V[:, 0], (hi - lo)[:, 1:2] * V[:, 1]
        ub = np.where(segment_distance_min(s1, v1, s2, v2) <= b.max_width, ub, -np.inf)
    if level is not None and b.rows is not None:
        lv = np.broadcast_to(np.asarray(level, dtype=float), ub.shape)
        redo = np.flatnonzero(ub > lv)
        if len(redo):
            ub[redo] = np.minimum(ub[redo], box_bound(b.rows, cid[redo], lo[redo], hi[redo], lv[redo]))
    return lb, np.maximum(ub, lb)


@dataclass(frozen=True)
class State:
    """Open nodes, the per-candidate bounds of everything discarded, and the best grip found."""

    cid: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    ub: np.ndarray
    closed_ub: np.ndarray  # per candidate: max upper bound of its discarded nodes (ub <= incumbent)
    parked: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # within rtol of the incumbent: reopened later
    best_lb: np.ndarray  # per candidate: best exact ε at an evaluated centre
    best_value: float
    best_cid: int
    best_at: np.ndarray | None
    evaluated: int
    rounds: int
    best_at_each: np.ndarray | None = None  # per candidate (C×k): where its ``best_lb`` was found (nan: nowhere)

    def upper(self) -> float:
        """A rigorous upper bound of ε over every candidate."""
        return float(max(self.closed_ub.max(initial=-np.inf), self.ub.max(initial=-np.inf),
                         self.parked[3].max(initial=-np.inf), self.best_value))

    def candidate_upper(self) -> np.ndarray:
        out = self.closed_ub.copy()
        np.maximum.at(out, self.cid, self.ub)
        np.maximum.at(out, self.parked[0], self.parked[3])
        return out


def _record(state: State, cid, lo, hi, lb) -> State:
    best_lb = state.best_lb.copy()
    np.maximum.at(best_lb, cid, lb)
    centres = 0.5 * (lo + hi)
    each = state.best_at_each
    if each is not None and len(lb):
        up = np.flatnonzero(lb > state.best_lb[cid])
        if len(up):
            order = up[np.lexsort((lb[up], cid[up]))]  # by candidate, then value: the last of a run is its best
            last = order[np.r_[cid[order][1:] != cid[order][:-1], True]]
            each = each.copy()
            each[cid[last]] = centres[last]
    value, bc, at = state.best_value, state.best_cid, state.best_at
    if len(lb) and lb.max() > value:
        i = int(np.argmax(lb))
        value, bc, at = float(lb[i]), int(cid[i]), centres[i]
    return replace(state, best_lb=best_lb, best_value=value, best_cid=bc, best_at=at, best_at_each=each)


def start(b: Batch) -> State:
    """The root node of every candidate, evaluated."""
    n = len(b.edges)
    cid = np.arange(n)
    lb, ub = evaluate(b, cid, b.LO, b.HI)
    k = b.LO.shape[1]
    parked = (np.zeros(0, int), np.zeros((0, k)), np.zeros((0, k)), np.zeros(0))
    s = State(cid=cid, lo=b.LO.copy(), hi=b.HI.copy(), ub=ub, closed_ub=np.full(n, -np.inf), parked=parked,
              best_lb=np.full(n, -np.inf), best_value=-np.inf, best_cid=-1, best_at=None, evaluated=n, rounds=0,
              best_at_each=np.full((n, k), np.nan))
    return _record(s, cid, b.LO, b.HI, lb)


def candidate_roots(b: Batch, cids: np.ndarray, bounds: np.ndarray, values: np.ndarray, at: np.ndarray) -> State:
    """The root boxes of candidates ``cids``, bounded by ``bounds`` (valid bounds of each, e.g. a proof's),
    with incumbents ``values`` found at fractions ``at`` (rows of nan: none), for :func:`refine` with
    ``each=True``; the centres are evaluated."""
    n, k = b.LO.shape
    lo, hi = b.LO[cids].copy(), b.HI[cids].copy()
    empty = (np.zeros(0, int), np.zeros((0, k)), np.zeros((0, k)), np.zeros(0))
    lb, _ = evaluate(b, cids, lo, hi)
    best_lb, each = np.full(n, -np.inf), np.full((n, k), np.nan)
    best_lb[cids], each[cids] = values, at
    s = State(cid=np.asarray(cids), lo=lo, hi=hi, ub=np.maximum(bounds, lb), closed_ub=np.full(n, -np.inf),
              parked=empty, best_lb=best_lb, best_value=-np.inf, best_cid=-1, best_at=None, evaluated=len(cids),
              rounds=0, best_at_each=each)
    return _record(s, np.asarray(cids), lo, hi, lb)


def with_incumbent(state: State, value: float, cid: int, at) -> State:
    """Offer an externally found grip (e.g. the NLP's, valued by qhull) as the incumbent."""
    if value > state.best_value:
        best_lb = state.best_lb.copy()
        each = state.best_at_each
        if value > best_lb[cid] and each is not None:
            each = each.copy()
            each[cid] = np.asarray(at, float)
        best_lb[cid] = max(best_lb[cid], value)
        return replace(state, best_value=float(value), best_cid=int(cid), best_at=np.asarray(at, float),
                       best_lb=best_lb, best_at_each=each)
    return state


def refine(b: Batch, state: State, rtol: float, max_nodes: int = 2_000_000, max_rounds: int = 400,
           second: bool = False, floor: float = -np.inf, each: bool = False) -> State:
    """Split open nodes (widest fraction first) until every node's bound is within ``rtol`` of the
    incumbent or the budget is spent.  ``second``: also use the second-order bound (``False`` is the
    first-order branch and bound as built before, kept for comparison).  ``floor``: a node bounded at or
    below it is settled whatever the incumbent (ε at or below the closure floor is no closure: a part
    whose best grip only touches closure, sup ε = 0, is proven in a few rounds instead of the budget).
    ``each``: every candidate against its own incumbent (its ``best_lb``) instead of the best of all: the
    candidates' own maxima are bracketed to ``rtol`` together (the ranked runners-up)."""
    pc, pl, ph, pu = state.parked
    s = replace(state, cid=np.r_[state.cid, pc], lo=np.r_[state.lo, pl], hi=np.r_[state.hi, ph], ub=np.r_[state.ub, pu],
                parked=(pc[:0], pl[:0], ph[:0], pu[:0]))
    while True:
        # no feasible centre yet (a jaw limit can rule out the root's): split everything (-inf, not nan)
        inc = s.best_lb[s.cid] if each else s.best_value
        with np.errstate(invalid="ignore"):  # -inf + inf where there is no incumbent yet: replaced by -inf
            thr = np.maximum(np.where(np.isfinite(inc), inc + rtol * np.maximum(np.abs(inc), 1e-12), -np.inf), floor)
        width = s.hi - s.lo
        keep = (s.ub > thr) & (width.max(-1, initial=0.0) > 1e-13)
        dead = ~keep & ((s.ub <= inc) | (s.ub <= floor))
        park = ~keep & ~dead
        closed = s.closed_ub.copy()
        np.maximum.at(closed, s.cid[dead], s.ub[dead])
        pc, pl, ph, pu = s.parked
        parked = (np.r_[pc, s.cid[park]], np.r_[pl, s.lo[park]], np.r_[ph, s.hi[park]], np.r_[pu, s.ub[park]])
        s = replace(s, cid=s.cid[keep], lo=s.lo[keep], hi=s.hi[keep], ub=s.ub[keep], closed_ub=closed,
                    parked=parked)
        if not len(s.cid) or s.evaluated >= max_nodes or s.rounds >= max_rounds:
            return s
        width = width[keep]
        dim = np.argmax(width, axis=-1)
        rows = np.arange(len(s.cid))
        mid = 0.5 * (s.lo[rows, dim] + s.hi[rows, dim])
        lo2, hi1 = s.lo.copy(), s.hi.copy()
        hi1[rows, dim], lo2[rows, dim] = mid, mid
        cid = np.concatenate([s.cid, s.cid])
        lo = np.concatenate([s.lo, lo2])
        hi = np.concatenate([hi1, s.hi])
        if each:
            lv = np.where(inc > 0, thr, np.inf)[keep]
            level = np.r_[lv, lv] if second else None
        else:
            level = float(thr) if second and s.best_value > 0 else None
        lb, ub = evaluate(b, cid, lo, hi, level)
        ub = np.maximum(np.minimum(ub, np.r_[s.ub, s.ub]), lb)  # a sub-box never exceeds its parent's bound
        s = replace(s, cid=cid, lo=lo, hi=hi, ub=ub, evaluated=s.evaluated + len(cid), rounds=s.rounds + 1)
        s = _record(s, cid, lo, hi, lb)


def epsilon_at(grip: Grip, at, quality: str) -> float:
    """Exact ε of one grip at fractions ``at`` (the vectorised formula, one point)."""
    return float(epsilon_batch(grip.wrenches(at)[None], quality, grip.per)[0])
