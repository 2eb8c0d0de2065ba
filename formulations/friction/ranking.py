"""The ranked edge tuples of a friction-grasp search, on the shared driver, as certified brackets.

The proof of the optimum (:mod:`.solver`) leaves every tuple with a bracket: its best evaluated box
centre (an achieved ε, ``lower``) and the rigorous bound of its boxes (``upper``).  The driver
(:func:`optigrip.formulations.search.best_first`, ``sense="max"``) takes the tuples best upper bound first,
values each by its ``lower`` (no NLP, no new branching) and stops when the K-th value beats the next
bound; the list is certified when no tuple left out of it has a bound above its K-th entry.  A listed
tuple's own maximum lies in its bracket; the proof refines a runner-up only until it cannot beat the
optimum, so brackets below the optimum may be wide (branching each to its own maximum measured 2.1 s ->
6.8 s on the bundled hexagon at top 5: left for the vectorised bounds of issue 25).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.search import Block, SearchContext, SearchStats, Solved, beats, best_first


@dataclass(frozen=True)
class Ranked:
    """One ranked tuple: its candidate row, the best ε found on it and its upper bound."""

    cid: int
    value: float
    upper: float


def rank(lower: np.ndarray, upper: np.ndarray, ctx: SearchContext) -> tuple[tuple[Ranked, ...], SearchStats, bool]:
    """The top ``ctx.top`` tuples by their achieved ``lower`` value, the driver's counts, and whether the
    list is certified: every tuple left out (discarded by the stop rule, or valued below the K-th entry) has
    ``upper`` at most the K-th value.  Tuples never evaluated at a feasible centre are not ranked; those
    whose best centre is not in closure (``lower <= 0``) are, as before, with their bound."""
    rows = np.flatnonzero(np.isfinite(upper))

    def solve(picks):
        return [Solved(float(lower[p.item]), key=int(p.item)) if np.isfinite(lower[p.item]) else
                Solved(None, status="proved") for p in picks]

    found = best_first([Block(rows, upper[rows])], solve, ctx, sense="max")
    listed = {int(p.item) for p, _ in found.top}
    st = found.stats
    certified = st.kth is not None and st.certified and all(
        beats(st.kth, float(upper[p.item]), "max", ctx.rtol) for p, _ in found.solved if int(p.item) not in listed)
    return tuple(Ranked(int(p.item), float(s.value), float(upper[p.item])) for p, s in found.top), st, certified
