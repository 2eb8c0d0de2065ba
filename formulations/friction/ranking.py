"""The ranked edge tuples of a friction-grasp search: the true top K, on the shared driver.

Each edge tuple is a candidate of :func:`optigrip.formulations.search.best_first` (``sense="max"``) with
the bound the proof of the optimum (:mod:`.solver`) left it (the rigorous bound of its boxes).  Solving a
candidate is certifying its value to ``rtol`` (``solver.RANK_RTOL``): its best evaluated box centre,
polished by the NLP (valued by qhull), is its incumbent; when the proof's bound is already within
``rtol`` of it nothing more is spent (the hexagon's symmetric copies of the optimum), otherwise the
branch and bound of :mod:`.bnb` runs on the tuple's own boxes (``refine(..., each=True)``: every tuple
against its own incumbent, the driver's stacked picks branched together in one vectorised pass).
``Pick.kth``, the K-th value known when the picks are taken, is that branch and bound's floor: a tuple
whose boxes all fall to or below it is proved out (``status="proved"``) without being refined to its
own maximum.  (Stacked picks, not the driver's ``refine`` hook: a coarse pass per tuple costs
serial rounds of LPs per tuple; that first version took 5.2 s on the bundled hexagon, this one 2.0 s.)

The driver's stop rule (the K-th value beats every discarded bound, within ``ctx.rtol``) then makes the
list the true top K, each listed value certified to ``rtol`` — a tuple whose budget ran out is reported
(``failed``) and the list is then not certified.  The optimum's own tuple enters as a ``known`` value
(its bracket is the result's).  With ``ctx.exhaustive`` every tuple is certified to its own maximum (no
K-th value floor): the reference the pruned ranking is tested against.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from optigrip.formulations.friction import bnb
from optigrip.formulations.search import Block, SearchContext, SearchStats, Solved, beats, best_first


@dataclass(frozen=True)
class Ranked:
    """One ranked tuple: its candidate row, its certified value (best exact ε found on it) and its upper
    bound (``value <= max ε of the tuple <= upper``), and whether that bracket closed to the tolerance."""

    cid: int
    value: float
    upper: float
    certified: bool


def rank(batch: bnb.Batch, state: bnb.State, best: tuple[int, float, float] | None, ctx: SearchContext, *,
         rtol: float, budget: int, floor: float, second: bool = True,
         polish: Callable[[int, np.ndarray], tuple[float, np.ndarray, int] | None] | None = None
         ) -> tuple[tuple[Ranked, ...], SearchStats, bool, dict]:
    """The top ``ctx.top`` edge tuples by certified ε.

    ``state``: the proof of the optimum (its per-tuple bounds); ``best``: the optimum's ``(cid, value,
    upper)`` (``None``: no grip); ``rtol``: the agreement tolerance a listed value is certified to;
    ``budget``: branch-and-bound nodes per tuple; ``floor``: ε at or below it is no closure (such tuples
    are not ranked); ``polish(cid, at)``: a grip's ε (achieved, e.g. the NLP's valued by qhull), its fractions and
    the NLP solves spent, from fractions ``at`` of tuple ``cid`` (``None``: none found) — a good incumbent
    closes a tuple's proof in a few rounds.  Returns the rows, the driver's counts, whether the list is
    certified (the stop rule holds and every listed bracket closed) and the work spent (nodes, NLPs)."""
    upper = state.candidate_upper()
    rows = np.flatnonzero(np.isfinite(upper) & (upper > floor))
    if best is not None:
        rows = rows[rows != best[0]]
    spent = {"bnb_nodes": 0, "nlps": 0, "closed_by_bound": 0}
    each = state.best_at_each
    k = state.lo.shape[1]

    def closed(value: float, bound: float) -> bool:
        return bound <= value + rtol * max(abs(value), 1e-12)

    def start(p) -> tuple[float, np.ndarray]:
        """A tuple's incumbent: its best evaluated centre, polished by the NLP unless that closes already."""
        cid = int(p.item)
        value = float(state.best_lb[cid])
        at = each[cid] if each is not None and np.all(np.isfinite(each[cid])) else np.full(k, np.nan)
        if not closed(value, p.bound) and polish is not None and np.all(np.isfinite(at)):
            got = polish(cid, np.asarray(at, float))
            if got is not None:
                spent["nlps"] += got[2]
                if got[0] > value:
                    value, at = float(got[0]), np.asarray(got[1], float)
        return value, at

    def solve(picks):
        starts = [start(p) for p in picks]
        out: list[Solved | None] = [None] * len(picks)
        todo = []
        for j, (p, (value, _)) in enumerate(zip(picks, starts)):
            if value > floor and closed(value, p.bound):  # the proof's bound already closes the bracket
                spent["closed_by_bound"] += 1
                out[j] = Solved(value, key=int(p.item), payload=float(p.bound))
            else:
                todo.append(j)
        if todo:  # the rest are branched together, each against its own incumbent
            kth = picks[0].kth
            low = floor if ctx.exhaustive or kth is None else max(floor, float(kth) * (1 + ctx.rtol))
            cids = np.array([int(picks[j].item) for j in todo])
            sub = bnb.candidate_roots(batch, cids, np.array([picks[j].bound for j in todo]),
                                      np.array([starts[j][0] for j in todo]), np.array([starts[j][1] for j in todo]))
            sub = bnb.refine(batch, sub, rtol, budget * len(todo), second=second, floor=low, each=True)
            spent["bnb_nodes"] += sub.evaluated
            ups = np.maximum(sub.candidate_upper(), sub.best_lb)
            for j, c in zip(todo, cids):
                up, value, p = float(ups[c]), float(sub.best_lb[c]), picks[j]
                if up <= floor or (not ctx.exhaustive and kth is not None and beats(kth, up, "max", ctx.rtol)):
                    out[j] = Solved(None, key=int(c), status="proved", payload=up)
                elif value > floor:
                    out[j] = Solved(value, key=int(c), payload=up)
                else:  # budget spent with no closure grip found, none ruled out
                    out[j] = Solved(None, key=int(c), status="failed", payload=up)
        return out

    known = () if best is None else (Solved(float(best[1]), key=int(best[0]), payload=float(best[2])),)
    found = best_first([Block(rows, upper[rows])], solve, ctx, sense="max", known=known,
                       stack=len(rows) if ctx.exhaustive else max(1, int(ctx.top)))
    out = []
    for p, s in found.top:
        cid = int(best[0]) if p is None else int(p.item)
        up = float(s.payload)
        out.append(Ranked(cid, float(s.value), up, up <= s.value + rtol * max(abs(s.value), 1e-12)))
    if best is not None:  # the reported grip heads the list when it ties the first value (round-off)
        mine = [r for r in out if r.cid == int(best[0])]
        if mine and out[0].cid != mine[0].cid and closed(mine[0].value, out[0].value):
            out = mine + [r for r in out if r.cid != int(best[0])]
    st = found.stats
    certified = st.certified and st.failed == 0 and all(r.certified for r in out)
    return tuple(out), st, certified, spent
