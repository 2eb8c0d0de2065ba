"""Solving a candidate (multi-start NLP + independent check) and the whole-polygon search with
pruning and ranking (docs/theory.md §2).

The search (:func:`search`) is best-first over certified lower bounds: exact values first (edge
triples whose closed-form ``H*`` lands on its edges, anti-parallel pairs), then the other candidates in
order of their bound, stopping when the next bound cannot beat the ``top``-th best value found.  Edge
triples whose ``H*`` misses its edges are bounded by their distance from the strips
(:func:`bounds.off_strip_excess`) or proved empty (:func:`bounds.empty_strips`); triples with a reflex
vertex by cells of direction arcs and edge fractions (:mod:`arc_bounds`), refined (``REFINE``) when
they reach the top of the queue.  Candidates with no grip are ruled out by proofs (normals or direction
arcs in one closed half-plane, an empty region).  ``exhaustive`` solves every candidate.
"""
from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import cmp_to_key
from itertools import combinations, product

import numpy as np

from optigrip.formulations.agreement import agree
from optigrip.formulations.backend import Solution
from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.prehension import analytic, arc_bounds, bounds, sampling
from optigrip.formulations.prehension.grips import (
    Candidate,
    Grip,
    grip_at,
    pair_instance,
    pair_start,
    solve_nlp,
    triple_instance,
)
from optigrip.formulations.search import Block, SearchContext, best_first
from optigrip.formulations.search import Solved as Found
from optigrip.models.result import Check, SearchStats

#: Relative tolerance for "same objective value" (ties); agreement is formulations/agreement.py.
TIE_TOL = 1e-7
#: Cells per vertex arc and edge of the vertex-triple bounds (arc_bounds): the first for every triple,
#: the others when a triple reaches the top of the best-first queue.
REFINE = (1, 3, 6)

@dataclass(frozen=True)
class Ctx:
    """What a solve needs besides the candidate."""

    objective: str
    weight: float
    mu: float
    solver: str
    options: Mapping
    starts: int = 4

    def value(self, g: Grip | None) -> float:
        if g is None:
            return np.inf
        total, largest = g.forces(self.weight, self.mu)
        return total if self.objective == "total" else largest

    def other(self, g: Grip) -> float:
        total, largest = g.forces(self.weight, self.mu)
        return largest if self.objective == "total" else total


@dataclass(frozen=True, eq=False)
class Solved:
    """A candidate's NLP grip, its independent reference, and the solves spent on it."""

    candidate: Candidate
    grip: Grip | None
    reference: analytic.Analytic
    check: Check
    solutions: tuple[Solution, ...] = ()


# --- one candidate ---------------------------------------------------------------------------------
def directions_can_span(cand: Candidate, samples: int = 9) -> bool:
    """Direction test: some choice of admissible force directions positively spans the plane."""
    choices = []
    for f in cand.features:
        if f.kind == "E":
            choices.append([f.n])
        else:
            w = np.linspace(0.0, 1.0, samples)
            d = (1 - w)[:, None] * f.na + w[:, None] * f.nb
            choices.append(list(d / np.linalg.norm(d, axis=1, keepdims=True)))
    for d1, d2, d3 in product(*choices):
        c = [d2[0] * d3[1] - d2[1] * d3[0], d3[0] * d1[1] - d3[1] * d1[0], d1[0] * d2[1] - d1[1] * d2[0]]
        if all(x > 1e-9 for x in c) or all(x < -1e-9 for x in c):
            return True
    return False


def reference(cand: Candidate, objective: str, dense: bool = True) -> analytic.Analytic:
    """The independent optimum: closed form / enumeration (edges, pairs) or dense sampling (vertices)."""
    if cand.kind == "pair":
        return analytic.antiparallel(*cand.features)
    if cand.kinds == "EEE":
        return analytic.edge_triple(cand.features)
    if not directions_can_span(cand):
        return analytic.Analytic(0.0, "direction-test")
    return sampling.dense_sampling(cand.features, objective, m=40 if dense else 8)


def reference_grip(cand: Candidate, ref: analytic.Analytic) -> Grip | None:
    if ref.Q <= 0:
        return None
    if cand.kind == "pair":
        return grip_at(cand, fractions=ref.fractions, method=ref.method, tol=1e-7)
    return grip_at(cand, H=ref.H, method=ref.method, tol=1e-7)


def nlp_grip(cand: Candidate, ctx: Ctx) -> tuple[Grip | None, tuple[Solution, ...]]:
    """Best NLP grip from independent starts: the best samples of each cell (triples) or a start
    with finger 1 between fingers 2 and 3 (pairs)."""
    if cand.kind == "pair":
        x0 = pair_start(cand)
        insts = [] if x0 is None else [pair_instance(cand, x0, ctx.objective)]
    else:
        found = sampling.seeds(cand.features, ctx.objective, m=8)[:ctx.starts]
        insts = [i for i in (triple_instance(cand, H0, ctx.objective) for _, H0 in found) if i is not None]
    best, sols = None, []
    for inst in insts:
        g = solve_nlp(cand, ctx.objective, inst, ctx.solver, ctx.options)
        sols.append(g.solution if g is not None else None)
        if g is not None and g.solution.ok and (best is None or ctx.value(g) < ctx.value(best)):
            best = g
    return best, tuple(s for s in sols if s is not None)


def compare(cand: Candidate, grip: Grip | None, ref: analytic.Analytic, ctx: Ctx) -> Check:
    """Agreement of the NLP's (re-evaluated) grip with the independent reference."""
    rg = reference_grip(cand, ref)
    ref_value = ctx.value(rg) if rg is not None else None
    bound = ctx.weight / ctx.mu
    details = {"bound_W_over_mu": bound}
    if ref.details.get("bound") is not None:
        details["pair_bound"] = bound / ref.details["bound"]
    if grip is None:
        agrees = ref.Q <= 0  # both say no grip
        return Check(ref.method, ref_value, agrees, {**details, "nlp": "no admissible grip"})
    value = ctx.value(grip)
    details["nlp_t"] = float(grip.solution.x[-1]) if grip.solution is not None else None
    method = ref.method
    bound_hit = ctx.objective == "total" and agree(value, bound)
    if bound_hit:
        details["bound_attained"] = True
    if bound_hit and cand_has_vertex(cand):
        # total >= W/mu always (docs/theory.md §2), and the independent evaluator confirms this grip reaches it:
        # a certificate of global optimality that needs no sampling (which can miss needle-like peaks)
        return Check("bound-W/mu", bound, True, {**details, "sampling_value": ref_value})
    if ref_value is None:
        return Check(method, None, False, {**details, "reason": "the reference found no grip"})
    agrees = agree(value, ref_value)  # forces: the reference is its own scale
    if not agrees and value < ref_value and ref.method == "dense-sampling":
        agrees = True  # a sampled grip only bounds the optimal force from above: a better NLP grip is fine
        details["reference_is_upper_bound"] = True
    return Check(method, ref_value, agrees, details)


def cand_has_vertex(cand: Candidate) -> bool:
    return cand.kind == "triple" and "V" in cand.kinds


def solve_candidate(cand: Candidate, ctx: Ctx) -> Solved:
    """NLP (multi-start) and independent reference for one candidate."""
    ref = reference(cand, ctx.objective)
    if ref.Q <= 0 and ref.method in ("direction-test", "empty-region"):
        return Solved(cand, None, ref, Check(ref.method, None, True, {"proof": ref.method}))
    grip, sols = nlp_grip(cand, ctx)
    return Solved(cand, grip, ref, compare(cand, grip, ref, ctx), sols)


# --- the whole polygon -----------------------------------------------------------------------------
def candidates(edges, vertices, anti_parallel) -> list[Candidate]:
    """Every feature triple (edges first) and every anti-parallel pair in both assignments (a list of
    objects: for small polygons and tests; :func:`search` works on index arrays instead)."""
    feats = list(edges) + list(vertices)
    out = [Candidate("triple", c) for c in combinations(feats, 3)]
    return out + _pairs(edges, anti_parallel)


def _pairs(edges, anti_parallel) -> list[Candidate]:
    by_index = {f.index: f for f in edges}
    out = []
    for i, j in anti_parallel:
        if i in by_index and j in by_index:
            out += [Candidate("pair", (by_index[i], by_index[j])), Candidate("pair", (by_index[j], by_index[i]))]
    return out


def rank_key(ctx: Ctx):
    def cmp(a: Grip, b: Grip) -> int:
        for va, vb in ((ctx.value(a), ctx.value(b)), (ctx.other(a), ctx.other(b))):
            if abs(va - vb) > TIE_TOL * max(abs(va), abs(vb)):
                return -1 if va < vb else 1
        ca, cb = a.clearance(), b.clearance()
        return 0 if ca == cb else (-1 if ca > cb else 1)
    return cmp_to_key(cmp)


@dataclass(frozen=True)
class SearchOutcome:
    """The ranked, checked top of a search, its statistics and its certificate."""

    ranking: tuple[Solved, ...]
    stats: SearchStats
    details: dict = field(default_factory=dict)     # counts by reason, the stop, the verification
    other_solutions: tuple[Solution, ...] = ()      # NLP solves spent on candidates outside the ranking
    edge_triples: object = None                     # the (M, 3) edge positions of every edge triple
    edge_solved: object = None                      # (M,) which edge triples were solved
    vertex_done: frozenset = frozenset()             # feature keys of triples with a vertex solved or failed
    vertex_proved: frozenset = frozenset()           # feature keys of triples with a vertex proved to have no grip


def _kth(values: list, k: int) -> float:
    return sorted(values)[k - 1] if len(values) >= k else np.inf


def _vertex_value(cand: Candidate, ctx: Ctx) -> tuple[Grip | None, tuple[Solution, ...], str]:
    """A triple with a reflex vertex solved by two routes: multi-start NLP, and dense sampling with
    local refinement when the NLP finds nothing; the better admissible grip (re-evaluated) wins."""
    g, sols = nlp_grip(cand, ctx)
    if g is not None:
        return g, sols, "nlp"
    ref = sampling.dense_sampling(cand.features, ctx.objective, m=24, refine_best=1)
    rg = reference_grip(cand, ref)
    return rg, sols, ("dense-sampling" if rg is not None else "none")


def _edge_grip(cand: Candidate, H, method: str) -> Grip | None:
    return grip_at(cand, H=np.asarray(H, dtype=float), method=method, tol=1e-7)


def search(edges, vertices, anti_parallel, ctx: Ctx, sctx: SearchContext | None = None) -> SearchOutcome:
    """Best-first search over every edge triple, triple with reflex vertices, and anti-parallel pair.

    Exact values first (closed forms of edge triples whose ``H*`` lands, anti-parallel pairs); then the
    other candidates in order of a certified lower bound (:mod:`bounds`), stopping when the next bound
    cannot beat the ``top``-th best value: every remaining candidate is pruned by its bound.  With
    ``exhaustive`` every candidate is solved.  A candidate whose solves find no grip, and that no proof
    rules out, is reported as failed.  ``sctx``: the driver's context (``top``, ``exhaustive``, progress).
    """
    t0 = time.perf_counter()
    sctx = replace(sctx or SearchContext(), rtol=TIE_TOL, label="prehension search")
    top, exhaustive = max(1, sctx.top), sctx.exhaustive
    unit = ctx.weight / ctx.mu
    feats = list(edges) + list(vertices)
    counts = {"edge_triples": 0, "vertex_triples": 0, "pairs": 0, "no_grip_proof": 0, "closed_form": 0,
              "enumerated": 0, "vertex_solved": 0, "solved_no_grip": 0}
    known: list[Grip] = []
    # edge triples, all at once
    E = EdgeArrays.of(edges)
    et = bounds.edge_triples(E, bounds.index_triples(len(edges)), sharpen=False)
    sharp = ctx.objective != "total" or not et.lands.any() or exhaustive
    if sharp:
        et = bounds.sharpened(E, et)   # W/mu is not reached by a closed form: sharper bounds
    counts["edge_triples"] = len(et.idx)
    lb_e = et.lower_bound(ctx.objective)
    edge_solved = et.lands.copy()
    land = np.flatnonzero(et.lands)
    counts["closed_form"] = len(land)
    if len(land):
        val = lb_e[land]
        other = et.sigma[land].max(axis=1) if ctx.objective == "total" else np.ones(len(land))
        fr = et.fractions[land]
        lengths = np.array([f.length for f in edges])[et.idx[land]]
        clear = (np.minimum(fr, 1 - fr) * lengths).min(axis=1)
        pick = land[np.lexsort((-clear, other, val))[:4 * top]]
        known += [g for g in (_edge_grip(Candidate("triple", tuple(edges[i] for i in et.idx[m])), et.H[m],
                                         "closed-form") for m in pick) if g is not None]
    # anti-parallel pairs: exact optimum each
    for cand in _pairs(edges, anti_parallel):
        counts["pairs"] += 1
        g = reference_grip(cand, analytic.antiparallel(*cand.features))
        if g is None:
            counts["solved_no_grip"] += 1  # the pair's closed form is exact: solved, with no grip
        else:
            known.append(g)
    floor = 1.0 if ctx.objective == "total" else 1.0 / 3.0     # Q <= 1; the largest of three shares
    start_kth = _kth([ctx.value(g) for g in known], top) / unit
    if not sharp and start_kth > floor * (1 + TIE_TOL):
        # fewer than ``top`` known grips reach W/mu: the theorem alone cannot stop the search, so the
        # edge triples get their sharper bounds after all (the closed forms and lands do not change)
        et = bounds.sharpened(E, et)
        lb_e = et.lower_bound(ctx.objective)
    counts["no_grip_proof"] += int((~et.spans).sum())
    # the rest, best first on their lower bounds: edge triples from a sorted array, triples with a
    # vertex from a heap whose bounds are refined (finer cells, arc_bounds) when they reach its top
    e_rest = np.flatnonzero(et.spans & ~et.lands)
    e_rest = e_rest[np.argsort(lb_e[e_rest], kind="stable")]
    ne = len(edges)
    vidx = bounds.index_triples(len(feats))
    vidx = vidx[vidx[:, 2] >= ne] if len(vidx) else vidx
    counts["vertex_triples"] = len(vidx)
    if not exhaustive and floor >= start_kth * (1 - TIE_TOL):
        lb_v = np.full(len(vidx), floor)   # the theorem alone prunes them all: no cells needed
    else:
        lb_v = np.maximum(floor, arc_bounds.arc_lower_bounds(feats, vidx, ctx.objective, cells=REFINE[0]))
    # the rest, best first on their lower bounds (the shared driver, sense "min", in units of W/mu): edge
    # triples (items >= 0), then triples with a vertex (items -1 - r), whose bounds are refined (finer
    # cells, arc_bounds) when they reach the top of the queue
    vertex_done: set = set()
    vertex_proved: set = set()
    failed: list[tuple[str, float]] = []

    def refine(pick, level):
        if pick.item >= 0 or level + 1 >= len(REFINE):
            return None
        r = -1 - int(pick.item)
        return float(arc_bounds.arc_lower_bounds(feats, vidx[r:r + 1], ctx.objective, cells=REFINE[level + 1])[0])

    def solve(picks):
        (pick,) = picks
        if pick.item >= 0:
            item = int(pick.item)
            cand = Candidate("triple", tuple(edges[i] for i in et.idx[item]))
            counts["enumerated"] += 1
            edge_solved[item] = True
            g = reference_grip(cand, analytic.edge_triple(cand.features))
            if g is None:
                counts["solved_no_grip"] += 1  # the enumeration is exact: an empty strip region
                return [Found(None, status="proved")]
            return [Found(ctx.value(g) / unit, payload=(g, ()))]
        item = tuple(feats[k] for k in vidx[-1 - int(pick.item)])
        key_v = tuple((f.kind, f.index) for f in item)
        if bounds.halfplane_proof(item) or bounds.region_proof(item, analytic.halfplanes):
            counts["no_grip_proof"] += 1
            vertex_proved.add(key_v)
            return [Found(None, status="proved")]
        cand = Candidate("triple", item)
        counts["vertex_solved"] += 1
        g, sols, _how = _vertex_value(cand, ctx)
        vertex_done.add(key_v)
        if g is None:
            failed.append((cand.label, pick.bound))
            return [Found(None, nlps=len(sols), status="failed")]
        return [Found(ctx.value(g) / unit, nlps=len(sols), payload=(g, sols))]

    found = best_first([Block(e_rest, lb_e[e_rest]), Block(-1 - np.arange(len(vidx)), lb_v)], solve,
                       sctx, sense="min", known=[Found(ctx.value(g) / unit, payload=(g, ())) for g in known],
                       refine=refine)
    known = [s.payload[0] for _, s in found.solved if s.payload is not None]
    solved_v = {id(s.payload[0]): s.payload[1] for _, s in found.solved if s.payload is not None and s.payload[1]}
    pruned, stop_bound = found.stats.pruned, found.stats.best_discarded
    known.sort(key=rank_key(ctx))
    ranking = []
    for g in known[:top]:
        sols = solved_v.get(id(g), ())
        s = solve_candidate(g.candidate, ctx)
        if s.grip is None or ctx.value(g) < ctx.value(s.grip) * (1 - TIE_TOL):
            # the search's grip is better than the NLP's: keep it, checked against the same reference
            s = Solved(g.candidate, g, s.reference, compare(g.candidate, g, s.reference, ctx), s.solutions + sols)
        ranking.append(s)
    key = rank_key(ctx)
    ranking = sorted((s for s in ranking if s.grip is not None), key=lambda s: key(s.grip)) + [
        s for s in ranking if s.grip is None]
    top_ids = {id(g) for g in known[:top]}
    others = tuple(sol for k, v in solved_v.items() if k not in top_ids for sol in v)
    best = ctx.value(ranking[0].grip) / unit if ranking and ranking[0].grip is not None else np.inf
    n_cand = counts["edge_triples"] + counts["vertex_triples"] + counts["pairs"]
    n_solved = counts["closed_form"] + counts["pairs"] + counts["enumerated"] + counts["vertex_solved"] - len(failed)
    beaten_by_failed = [lab for lab, lb in failed if lb < best * (1 - TIE_TOL)]
    gap = None if stop_bound is None else float((stop_bound - _kth([ctx.value(g) for g in known], top) / unit) * unit)
    stats = SearchStats(candidates=n_cand, pruned_by_bound=pruned + counts["no_grip_proof"],
                        solved=n_solved, failed=len(failed), seconds=time.perf_counter() - t0, bound_gap=gap,
                        exhaustive=exhaustive, failed_candidates=tuple(lab for lab, _ in failed))
    details = {**counts, "pruned_by_bound_at_stop": pruned, "stop_bound": None if stop_bound is None else
               stop_bound * unit, "failed_could_win": beaten_by_failed,
               "certified": not beaten_by_failed}
    return SearchOutcome(tuple(ranking), stats, details, others, et.idx, edge_solved, frozenset(vertex_done),
                         frozenset(vertex_proved))
