"""The semiclosure search as a certified branch-and-bound over edge quadruples.

Stages (every discarded quadruple is discarded by a certificate, see :mod:`.bounds`):

1. every 4-multiset of admissible edges (>= 3 distinct) gets ``F0``, vectorised;
2. the incumbent is the best flat grip: four fingers at G's projections have value ``F0`` exactly
   (``F0`` bounds every grip below and they attain it); three such fingers are the multiset repeating one;
3. quadruples with ``F0`` below the incumbent get the torque-aware box bound; those left that cannot be
   in strict closure in either orientation (the sign test's corner condition, vectorised) are pruned:
   their grips are flat or mixed, priced by the flat incumbent; the rest get the cell bound;
4. survivors in ascending order of bound: stop when the next bound reaches the incumbent; else one
   SOCP of the certificate at ``t = incumbent`` per orientation proves the quadruple cannot win, or
   the NLP solves it (and may lower the incumbent);
5. at the end every NLP-solved runner-up whose bound is below the answer is proven by the SOCP at
   ``t = answer``, else by the full bisection; one that cannot be proven is reported as failed.

Nothing is compared with absolute tolerances: bounds are scale-free and ``RTOL`` is relative.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from itertools import chain, combinations

import numpy as np

from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.formulations.search import SearchStats as DriverStats
from optigrip.formulations.semiclosure import bounds, certificate
from optigrip.formulations.semiclosure.search import Outcome, flat_grip, quadruple, solve_quadruple
from optigrip.models.closure import signed_dets_affine
from optigrip.models.polygon import Polygon

#: A quadruple whose lower bound is within this relative distance of the incumbent cannot improve it
#: by more than this: it is pruned (far below the 1e-5 agreement demanded of the answer).
RTOL = 1e-9


@dataclass(frozen=True)
class Edges:
    """Per admissible edge: inward normal, torque line ``tau0 + at * tau1`` (units of the diameter) and
    the admissible fraction interval ``[flo, fhi]`` after the margin."""

    index: np.ndarray
    normal: np.ndarray
    tau0: np.ndarray
    tau1: np.ndarray
    flo: np.ndarray
    fhi: np.ndarray

    @property
    def through_g(self) -> np.ndarray:
        """Edges on which a finger can push through G (torque 0 inside the admissible interval)."""
        a, b = self.tau0 + self.flo * self.tau1, self.tau0 + self.fhi * self.tau1
        return (np.minimum(a, b) <= 0.0) & (np.maximum(a, b) >= 0.0)


def admissible_edges(polygon: Polygon, center, margin: float = 0.0) -> Edges:
    """The edges that keep room for a contact after ``margin`` (all of them at margin 0)."""
    rows = []
    for e in range(polygon.n):
        iv = polygon.fraction_interval(e, margin)
        if iv is None:
            continue
        t0, t1 = polygon.torque_line(e, center)
        rows.append((e, *polygon.inward_normal(e), t0 / polygon.diameter, t1 / polygon.diameter, *iv))
    a = np.array(rows, dtype=float).reshape(-1, 7)
    return Edges(a[:, 0].astype(int), a[:, 1:3], a[:, 3], a[:, 4], a[:, 5], a[:, 6])


@dataclass(frozen=True)
class Stage:
    """Quadruples (rows of local edge indices) pruned by one bound, with their witnesses."""

    name: str
    quads: np.ndarray
    witnesses: np.ndarray  # (m, 4) for a box, (m, cells, 4) for a cell split
    cells: int = 1


@dataclass(frozen=True)
class Pruned:
    """What the pruned search did: outcomes of the NLP-solved quadruples, the stages' certificates,
    the SOCP proofs and the quadruples that could not be proven."""

    edges: Edges
    candidates: int
    outcomes: tuple[Outcome, ...]
    stages: tuple[Stage, ...]
    socp_pruned: tuple[tuple[int, ...], ...]
    proven_at_answer: tuple[tuple[int, ...], ...]
    unproven: tuple[tuple[int, ...], ...]
    bound_gap: float | None
    seconds: float
    flat_incumbent: float = np.inf
    notes: dict = field(default_factory=dict)
    no_closure: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=int))  # polygon edge rows
    stats: DriverStats | None = None  # the driver's counts and proof (best discarded bound vs K-th value)

    @property
    def ranked(self) -> list[Outcome]:
        return sorted((o for o in self.outcomes if o.grip is not None), key=lambda o: o.grip.value)

    @property
    def pruned_by_bound(self) -> int:
        return sum(len(s.quads) for s in self.stages) + len(self.socp_pruned) + len(self.no_closure)


def quadruple_array(m: int) -> np.ndarray:
    """All 4-multisets of ``m`` edges with at least 3 distinct, as sorted rows ``(M, 4)`` in
    lexicographic order (the order of :func:`models.closure.multisets`), built without a Python loop
    per row."""
    def combos(k):
        flat = np.fromiter(chain.from_iterable(combinations(range(m), k)), dtype=np.int64)
        return flat.reshape(-1, k)
    four, three = combos(4), combos(3)
    rows = [four] + [three[:, [0, 0, 1, 2]], three[:, [0, 1, 1, 2]], three[:, [0, 1, 2, 2]]]
    out = np.concatenate(rows) if m >= 3 else np.zeros((0, 4), dtype=np.int64)
    return out[np.lexsort(out.T[::-1])]


def _orientation_possible(quad, s: int) -> bool:
    """Necessary for strict closure in orientation ``s``: every ``s D_m`` (affine in the fractions) is
    positive somewhere in the fraction box; its maximum over the box sits at a corner, in closed form."""
    A, b = signed_dets_affine(quad.lines)
    lo = np.array([ln.lo for ln in quad.lines])
    hi = np.array([ln.hi for ln in quad.lines])
    best = s * b + np.maximum(s * A * lo, s * A * hi).sum(axis=1)
    return bool(np.all(best > 0))


def _socp_proves(quad, objective: str, t: float) -> bool:
    """No strict-closure grip of ``quad`` has ``F <= t``: per orientation, impossible by the corner test
    or proven by the certificate's SOCP at ``t`` (flat grips are priced by the flat incumbent)."""
    lo, hi = quad.torque_box
    return all(not _orientation_possible(quad, s) or certificate.exceeds(quad.directions, lo, hi, s, objective, t)
               for s in (1, -1))


def _certified_lower(quad, objective: str) -> float:
    """The bisection's global lower bound over both orientations (flat grips priced apart)."""
    lo, hi = quad.torque_box
    return min(certificate.certify(quad.directions, lo, hi, s, objective).lower for s in (1, -1))


def _seed(E: Edges, Q, d, F0, objective: str, top: int = 400, k: int = 3, rank: int = 1):
    """``(index, value, kth)``: the quadruple with the best grid grip among the ``top`` smallest ``F0`` (an
    achieved value), and the ``rank``-th best grid value of distinct quadruples among them (``inf``: fewer),
    an upper bound of the true ``rank``-th best value."""
    cand = np.argsort(F0, kind="stable")[:top]
    cand = cand[np.isfinite(F0[cand])]
    if len(cand) == 0:
        return None, np.inf, np.inf
    tau0, tau1, flo, fhi = (getattr(E, key)[Q[cand]] for key in ("tau0", "tau1", "flo", "fhi"))
    val, _ = bounds.grid_best(d[cand], tau0, tau1, flo, fhi, objective, k)
    j = int(np.argmin(val))
    kth = float(np.sort(val)[rank - 1]) if len(val) >= rank else np.inf
    return ((int(cand[j]), float(val[j])) if np.isfinite(val[j]) else (None, np.inf)) + (kth,)


def prove_runners_up(outcomes, lower_bounds, answer: float, objective: str):
    """``(proven, unproven)`` edge tuples of the solved quadruples other than the winner whose lower bound
    is below ``answer``: proven by one SOCP at ``t = answer`` per orientation, else by the full bisection.
    Flat grips need no proof here: their values are ``F0`` of edges through G, never below the answer's
    flat incumbent."""
    ranked = sorted((o for o in outcomes if o.grip is not None), key=lambda o: o.grip.value)
    winner = ranked[0] if ranked else None
    proven, unproven = [], []
    if not np.isfinite(answer):
        return proven, unproven
    for o, lb in zip(outcomes, lower_bounds):
        if o is winner or lb >= answer * (1 - RTOL):
            continue
        if _socp_proves(o.quad, objective, answer * (1 - RTOL)) or _certified_lower(o.quad, objective) >= answer * (
                1 - 1e-6):
            proven.append(o.quad.edges)
        else:
            unproven.append(o.quad.edges)
    return proven, unproven


def search_pruned(polygon: Polygon, center, objective: str, solver: str, options=None, margin: float = 0.0,
                  ctx: SearchContext | None = None, cells: int = 2) -> Pruned:
    """Certified best-first search for the true top ``ctx.top`` quadruples (module docstring).

    The stages prune at ``T``, an upper bound of the K-th best value: the K-th best known value, or while
    fewer than K are known, the K-th of the known and grid values (each achieved by a grip).  The rest is
    the shared driver's (:func:`optigrip.formulations.search.best_first`, ``sense="min"``): survivors in
    order of their cell bound, and quadruples with no strict closure whose flat grips may still enter the
    top K, stopping when the K-th best value found beats the next bound."""
    ctx = ctx or SearchContext(top=1, rtol=RTOL)
    top = max(1, ctx.top)
    t_start = time.perf_counter()
    E = admissible_edges(polygon, center, margin)
    Q = quadruple_array(len(E.index))
    if len(Q) == 0:
        return Pruned(E, 0, (), (), (), (), (), None, time.perf_counter() - t_start)
    d = E.normal[Q]
    F0, w0 = bounds.f0(d, objective)
    flat = E.through_g[Q].all(axis=1) & np.isfinite(F0)
    flat_best = int(np.flatnonzero(flat)[np.argmin(F0[flat])]) if flat.any() else None
    flat_value = float(F0[flat_best]) if flat_best is not None else np.inf
    grid_best, _, grid_kth = _seed(E, Q, d, F0, objective, rank=top)

    def quad(i):
        return quadruple(polygon, center, E.index[Q[i]], margin)

    # the seeds: the best flat grip (value F0, exact) and the best grid grip, solved first
    outcomes, solved_bounds, seeds = [], [], [i for i in dict.fromkeys((flat_best, grid_best)) if i is not None]
    known = [Solved(flat_value, key=flat_best)] if flat_best is not None else []
    for i in seeds:
        o = solve_quadruple(quad(i), objective, solver, options)
        outcomes.append(o)
        solved_bounds.append(float(F0[i]))
        if o.grip is not None:
            known.append(Solved(o.grip.value, key=i, nlps=len(o.solutions)))

    def kth_known() -> float:
        best = {}
        for s in known:
            best[s.key] = min(best.get(s.key, np.inf), s.value)
        vals = sorted(best.values())
        return vals[top - 1] if len(vals) >= top else np.inf

    T, level = kth_known(), 1 - RTOL
    if not np.isfinite(T) and top > 1:  # fewer than K known: K grid or flat grips (F0 of quadruples with
        # every finger through G) of distinct quadruples bound it; they are not solved yet: keep their ties
        flat_kth = float(np.partition(F0[flat], top - 1)[top - 1]) if flat.sum() >= top else np.inf
        T, level = min(grid_kth, flat_kth), 1 + RTOL

    def cut(v):
        return v >= T * level if np.isfinite(T) else ~np.isfinite(v)

    stages = []
    alive = ~cut(F0)
    alive[seeds] = False
    pruned0 = ~alive
    pruned0[seeds] = False
    stages.append(Stage("F0", E.index[Q[pruned0]], w0[pruned0]))
    idx = np.flatnonzero(alive)
    tau0, tau1, flo, fhi = (getattr(E, k)[Q[idx]] for k in ("tau0", "tau1", "flo", "fhi"))
    a, b = tau0 + flo * tau1, tau0 + fhi * tau1
    B, wB = bounds.box_bound(d[idx], np.minimum(a, b), np.maximum(a, b), objective)
    keep = ~cut(B)
    stages.append(Stage("box", E.index[Q[idx[~keep]]], wB[~keep]))
    # no strict closure in either orientation: every grip is flat or mixed, worth F0 of fingers through G
    # (never below the best flat grip, nor below B); most survivors of the box bound on round polygons are
    # such.  Those whose flat grips might still enter the top K are solved (sign test + closed form, no NLP)
    shut = ~bounds.closure_possible(d[idx], np.minimum(a, b), np.maximum(a, b)).any(axis=1) & keep
    shut_lb = np.maximum(B[shut], flat_value)
    shut_idx, shut_open = idx[shut], ~cut(shut_lb)
    keep &= ~shut
    idx, tau0, tau1, flo, fhi = idx[keep], tau0[keep], tau1[keep], flo[keep], fhi[keep]
    Bc, wC = bounds.cell_bound(d[idx], tau0, tau1, flo, fhi, objective, cells, (B[keep], wB[keep]))
    keep = ~cut(Bc)
    stages.append(Stage(f"cells{cells}", E.index[Q[idx[~keep]]], wC[~keep], cells ** 4))
    idx, Bc, wC = idx[keep], Bc[keep], wC[keep]

    # a better incumbent before any SOCP: the best grid grip among the survivors, confirmed by its NLP
    if len(idx):
        gv, _ = bounds.grid_best(d[idx], *(getattr(E, k)[Q[idx]] for k in ("tau0", "tau1", "flo", "fhi")),
                                 objective, 3)
        j = int(np.argmin(gv))
        if gv[j] < kth_known() * (1 - RTOL):
            o = solve_quadruple(quad(idx[j]), objective, solver, options)
            outcomes.append(o)
            solved_bounds.append(float(Bc[j]))
            if o.grip is not None:
                known.append(Solved(o.grip.value, key=int(idx[j]), nlps=len(o.solutions)))
            idx, Bc, wC = np.delete(idx, j), np.delete(Bc, j), np.delete(wC, j, axis=0)

    socp_pruned, m = [], len(idx)
    rows = np.r_[idx, shut_idx[shut_open]]

    def solve(picks):
        (p,) = picks
        i, q = int(rows[p.item]), quad(int(rows[p.item]))
        if p.item < m and p.kth is not None and _socp_proves(q, objective, p.kth * (1 - RTOL)):
            grip = flat_grip(q, objective)  # no strict-closure grip below the K-th value: only flat ones can
            if grip is None or grip.value >= p.kth * (1 - RTOL):
                socp_pruned.append(q.edges)
                return [Solved(None, status="proved")]
            o = Outcome(q, (), (), grip)
        else:
            o = solve_quadruple(q, objective, solver, options)
        outcomes.append(o)
        solved_bounds.append(float(p.bound))
        status = "solved" if o.grip is not None else "failed" if o.failed else "proved"
        return [Solved(None if o.grip is None else o.grip.value, key=i, nlps=len(o.solutions), status=status)]

    found = best_first([Block(np.arange(m), Bc), Block(np.arange(m, len(rows)), shut_lb[shut_open])], solve,
                       replace(ctx, rtol=RTOL), sense="min", known=known)
    left = np.array([int(pk.item) for lf in found.left for pk in lf.picks()], dtype=int)
    stop_rows = np.sort(left[left < m])
    if len(stop_rows):  # pruned by the stop rule: their cell bounds are certificates too
        stages.append(Stage(f"cells{cells}-stop", E.index[Q[idx[stop_rows]]], wC[stop_rows], cells ** 4))
    no_closure = E.index[Q[np.r_[shut_idx[~shut_open], rows[np.sort(left[left >= m])]]]]

    # runners-up solved by the NLP (a local method): prove they cannot beat the answer
    ranked = sorted((o for o in outcomes if o.grip is not None), key=lambda o: o.grip.value)
    answer = ranked[0].grip.value if ranked else np.inf
    proven, unproven = prove_runners_up(outcomes, solved_bounds, answer, objective)
    st = found.stats
    gap = float(answer - st.best_discarded) if st.best_discarded is not None and np.isfinite(answer) else None
    kth = ranked[top - 1].grip.value if len(ranked) >= top else None
    notes = {"top": top, "stage_threshold": T, "kth": kth, "driver_certified": st.certified,
             "ranking_certified": st.certified and (kth is None or not np.isfinite(T) or kth <= T * (1 + RTOL)),
             "solved_flat_only": sum(1 for o in outcomes if o.grip is not None and o.grip.source == "through-G"
                                     and not o.solutions)}
    return Pruned(E, len(Q), tuple(outcomes), tuple(stages), tuple(socp_pruned), tuple(proven), tuple(unproven),
                  gap, time.perf_counter() - t_start, flat_value, notes=notes, no_closure=no_closure,
                  stats=st)
