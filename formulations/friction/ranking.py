"""The ranked edge tuples of a friction-grasp search: the true top K, on the shared driver.

Each edge tuple is a candidate of :func:`optigrip.formulations.search.best_first` (``sense="max"``) with
the bound the proof of the optimum (:mod:`.solver`) left it (the rigorous bound of its boxes).  Solving a
candidate is certifying its value: the branch and bound of :mod:`.bnb` on that tuple alone, from its root
box (bounded by the proof's bound), until its upper bound is within ``rtol`` (the agreement tolerance) of
its best exact ε at a box centre — the value ranked, ``upper`` beside it.  Only tuples that can enter the
top K pay for that:

* ``refine`` (level 0): a coarse pass (``RTOL_COARSE``) tightens a tuple's bound before it is solved,
  so the driver re-queues it and ranks it against the others by a tighter bound;
* ``Pick.kth``: the K-th value known when the tuple is taken is the branch and bound's floor, so a
  tuple whose boxes all fall to or below it is proved out (``status="proved"``) without being refined to
  its own maximum.

The driver's stop rule (the K-th value beats every discarded bound, within ``rtol``) then makes the list
the true top K, each listed value certified to ``rtol`` unless its budget ran out (reported: the list is
then not certified).  The optimum's own tuple enters as a ``known`` value (its bracket is the result's).
With ``ctx.exhaustive`` every tuple is certified to its own maximum (no floor, no refinement): the
reference the pruned ranking is tested against.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from optigrip.formulations.friction import bnb
from optigrip.formulations.search import Block, SearchContext, SearchStats, Solved, beats, best_first

#: The coarse pass of a tuple (the driver's ``refine``) and the certified one (its ``solve``).
RTOL_COARSE = 1e-3
#: Branch-and-bound rounds of the driver's ``refine`` step (a tuple's bound before it is solved).
REFINE_ROUNDS = 6


@dataclass(frozen=True)
class Ranked:
    """One ranked tuple: its candidate row, its certified value (best exact ε found on it) and its upper
    bound (``value <= max ε of the tuple <= upper``), and whether that bracket closed to the tolerance."""

    cid: int
    value: float
    upper: float
    certified: bool


def _root(batch: bnb.Batch, state: bnb.State, cid: int, bound: float) -> bnb.State:
    """A branch-and-bound state holding one tuple's root box, bounded by ``bound`` (its proof's bound), its
    centre evaluated."""
    k = state.lo.shape[1]
    n = len(state.best_lb)
    lo, hi = batch.LO[cid:cid + 1].copy(), batch.HI[cid:cid + 1].copy()
    empty = (np.zeros(0, int), np.zeros((0, k)), np.zeros((0, k)), np.zeros(0))
    lb, _ = bnb.evaluate(batch, np.array([cid]), lo, hi)
    at = 0.5 * (lo[0] + hi[0]) if np.isfinite(lb[0]) else None
    return bnb.State(cid=np.array([cid]), lo=lo, hi=hi, ub=np.array([max(bound, float(lb[0]))]),
                     closed_ub=np.full(n, -np.inf), parked=empty, best_lb=np.full(n, -np.inf),
                     best_value=float(lb[0]), best_cid=cid, best_at=at, evaluated=1, rounds=0)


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
    subs: dict[int, bnb.State] = {}
    spent = {"bnb_nodes": 0, "nlps": 0, "closed_by_bound": 0}
    each = state.best_at_each

    def low(pick) -> float:
        """The tuple's floor: ε at or below it is no closure, or (pruned search) below the K-th value."""
        if ctx.exhaustive or pick.kth is None:
            return floor
        return max(floor, float(pick.kth) * (1 + ctx.rtol))

    def run(pick, tol: float, rounds: int = 400) -> bnb.State:
        cid = int(pick.item)
        sub = subs.get(cid) or _root(batch, state, cid, float(pick.bound))
        before = sub.evaluated
        sub = bnb.refine(batch, sub, tol, budget, max_rounds=sub.rounds + rounds, second=second, floor=low(pick))
        spent["bnb_nodes"] += sub.evaluated - before
        subs[cid] = sub
        return sub

    def refine(pick, level):
        """A few coarse rounds on a tuple taken once the K-th value is known: its bound tightens (or falls
        below the K-th value) before an NLP is spent on it."""
        if level or pick.kth is None or ctx.exhaustive:
            return None
        return run(pick, RTOL_COARSE, REFINE_ROUNDS).upper()

    def closed(value: float, bound: float) -> bool:
        return bound <= value + rtol * max(abs(value), 1e-12)

    def solve(picks):
        out = []
        for p in picks:
            cid = int(p.item)
            value = float(state.best_lb[cid])
            at = each[cid] if each is not None and np.all(np.isfinite(each[cid])) else None
            sub = subs.get(cid)
            if sub is not None and sub.best_value > value:
                value, at = sub.best_value, sub.best_at
            if not closed(value, p.bound) and polish is not None and at is not None:
                got = polish(cid, np.asarray(at, float))
                if got is not None:
                    spent["nlps"] += got[2]
                    if got[0] > value:
                        value, at = float(got[0]), got[1]
            if value > floor and closed(value, p.bound):  # the proof's bound already closes the bracket
                spent["closed_by_bound"] += 1
                out.append(Solved(value, key=cid, payload=float(p.bound)))
                continue
            sub = subs.get(cid) or _root(batch, state, cid, float(p.bound))
            if at is not None and value > sub.best_value:
                sub = bnb.with_incumbent(sub, value, cid, at)
            subs[cid] = sub
            sub = run(p, rtol)
            up, value = sub.upper(), sub.best_value
            if up <= floor or (not ctx.exhaustive and p.kth is not None and beats(p.kth, up, "max", ctx.rtol)):
                out.append(Solved(None, key=cid, status="proved", payload=up))
            elif value > floor:
                out.append(Solved(float(value), key=cid, payload=up))
            else:  # budget spent with no closure grip found, none ruled out
                out.append(Solved(None, key=cid, status="failed", payload=up))
        return out

    known = () if best is None else (Solved(float(best[1]), key=int(best[0]), payload=float(best[2])),)
    found = best_first([Block(rows, upper[rows])], solve, ctx, sense="max", known=known,
                       refine=None if ctx.exhaustive else refine)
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
