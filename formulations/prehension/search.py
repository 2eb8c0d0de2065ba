"""Solving a candidate (multi-start NLP + independent check) and the whole-polygon search with
pruning and ranking (SPEC §2).

Pruning happens before any NLP: the direction test (can the force directions positively span?), the
empty H-region, the closed form (an edge triple whose ``H*`` projects onto its edges reaches the bound
``W/mu`` exactly), and the bound itself (a candidate whose lower bound on the force exceeds the
``top``-th best value found so far cannot enter the ranking).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cmp_to_key
from itertools import combinations, product

import numpy as np
from optigrip.formulations.backend import Solution
from optigrip.formulations.prehension import analytic, sampling
from optigrip.formulations.prehension.grips import (
    Candidate,
    Grip,
    grip_at,
    pair_instance,
    pair_start,
    solve_nlp,
    triple_instance,
)
from optigrip.models.result import Check
from optigrip.reporting.progress import track

#: Relative tolerance for "same objective value" (ties) and for NLP/check agreement.
TIE_TOL = 1e-7
AGREE_TOL = 1e-5

#: Ipopt settings for these small, often ill-conditioned NLPs: start near the given point (small
#: barrier), and tight constraint tolerances because contact-triangle areas can be tiny.
IPOPT_DEFAULTS = {"ipopt": {"tol": 1e-12, "constr_viol_tol": 1e-14, "mu_init": 1e-6, "bound_push": 1e-8,
                            "bound_frac": 1e-8}}


#: CasADi's SQP with an L-BFGS Hessian: about 8x faster than Ipopt on these 3-variable NLPs; when it
#: does not report success, :func:`grips.solve_nlp` re-solves the instance with Ipopt.
SQP_DEFAULTS = {"hessian_approximation": "limited-memory", "max_iter": 200, "min_step_size": 1e-16}


def nlp_options(solver: str, options: Mapping) -> dict:
    """The plugin options used for prehension NLPs: these defaults under the user's options."""
    if solver == "sqpmethod":
        return {**SQP_DEFAULTS, **dict(options)}
    if solver != "ipopt":
        return dict(options)
    user = dict(options)
    return {**IPOPT_DEFAULTS, **user, "ipopt": {**IPOPT_DEFAULTS["ipopt"], **user.get("ipopt", {})}}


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
    bound_hit = ctx.objective == "total" and abs(value - bound) <= AGREE_TOL * bound
    if bound_hit:
        details["bound_attained"] = True
    if bound_hit and cand_has_vertex(cand):
        # total >= W/mu always (SPEC §2), and the independent evaluator confirms this grip reaches it:
        # a certificate of global optimality that needs no sampling (which can miss needle-like peaks)
        return Check("bound-W/mu", bound, True, {**details, "sampling_value": ref_value})
    if ref_value is None:
        return Check(method, None, False, {**details, "reason": "the reference found no grip"})
    agrees = abs(value - ref_value) <= AGREE_TOL * ref_value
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
    """Every feature triple (edges first) and every anti-parallel pair in both assignments."""
    feats = list(edges) + list(vertices)
    out = [Candidate("triple", c) for c in combinations(feats, 3)]
    by_index = {f.index: f for f in edges}
    for i, j in anti_parallel:
        if i in by_index and j in by_index:
            out += [Candidate("pair", (by_index[i], by_index[j])), Candidate("pair", (by_index[j], by_index[i]))]
    return out


def _lower_bound(cand: Candidate, ctx: Ctx) -> float:
    """A cheap lower bound on the candidate's force (the W/mu bound, scaled by max sigma for `max`)."""
    bound = ctx.weight / ctx.mu
    if cand.kinds == "EEE" and ctx.objective == "max":
        cf = analytic.edge_closed_form(cand.features)
        return bound * max(cf[2]) if cf else np.inf
    if cand.kind == "pair":
        ub = analytic.antiparallel_bound(*cand.features)
        return bound / ub * (0.5 if ctx.objective == "max" else 1.0)
    return bound if ctx.objective == "total" else bound / 3.0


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
    ranking: tuple[Solved, ...]
    stats: dict = field(default_factory=dict)
    other_solutions: tuple[Solution, ...] = ()  # NLP solves spent on candidates outside the ranking


def _kth(values: list, k: int) -> float:
    return sorted(values)[k - 1] if len(values) >= k else np.inf


def search(cands: list[Candidate], ctx: Ctx, top: int, progress=None) -> SearchOutcome:
    """Evaluate every candidate cheaply (pruning first), rank, then NLP-solve and check the top."""
    top = max(1, top)
    stats = {"candidates": len(cands), "direction_test": 0, "empty_region": 0, "closed_form": 0,
             "bound_pruned": 0, "enumerated": 0, "vertex_nlp": 0}
    grips: list[Grip] = []
    solved_v: dict[int, Solved] = {}
    deferred = []
    # pass 1: closed forms and pairs (cheap, exact)
    for cand in cands:
        if cand.kinds == "EEE":
            cf = analytic.edge_closed_form(cand.features)
            if cf is None:
                stats["direction_test"] += 1
                continue
            H, fr, _ = cf
            if all(f.lo - 1e-9 <= x <= f.hi + 1e-9 for f, x in zip(cand.features, fr)):
                stats["closed_form"] += 1
                g = grip_at(cand, H=np.array(H), method="closed-form", tol=1e-7)
                if g is not None:
                    grips.append(g)
                continue
            deferred.append(cand)
        elif cand.kind == "pair":
            ref = analytic.antiparallel(*cand.features)
            g = reference_grip(cand, ref)
            if g is None:
                stats["empty_region"] += 1
            else:
                grips.append(g)
        elif not directions_can_span(cand):
            stats["direction_test"] += 1
        else:
            deferred.append(cand)
    # pass 2: the rest, cheapest lower bound first, skipped when it cannot enter the top
    deferred.sort(key=lambda c: _lower_bound(c, ctx))
    for cand in track(deferred, len(deferred), "prehension search", enabled=progress):
        kth = _kth([ctx.value(g) for g in grips], top)
        # an edge triple whose H* left its edges has Q < 1 strictly: it cannot tie at the bound W/mu
        strict = cand.kinds == "EEE" and ctx.objective == "total"
        lb = _lower_bound(cand, ctx)
        if lb > kth * (1 + TIE_TOL) or (strict and lb >= kth * (1 - TIE_TOL)):
            stats["bound_pruned"] += 1
            continue
        if cand.kinds == "EEE":
            stats["enumerated"] += 1
            g = reference_grip(cand, analytic.edge_triple(cand.features))
        else:
            stats["vertex_nlp"] += 1
            g, sols = nlp_grip(cand, ctx)
            if g is not None:
                solved_v[id(g)] = Solved(cand, g, analytic.Analytic(0.0, "pending"), Check("pending", None, True),
                                         sols)
        if g is None:
            stats["empty_region"] += 1
        else:
            grips.append(g)
    grips.sort(key=rank_key(ctx))
    # pass 3: NLP + independent check for the ranked top
    ranking = []
    for g in grips[:top]:
        if id(g) in solved_v:
            pre = solved_v[id(g)]
            ref = reference(g.candidate, ctx.objective)
            ranking.append(Solved(g.candidate, g, ref, compare(g.candidate, g, ref, ctx), pre.solutions))
        else:
            ranking.append(solve_candidate(g.candidate, ctx))
    top_ids = {id(g) for g in grips[:top]}
    others = tuple(sol for k, v in solved_v.items() if k not in top_ids for sol in v.solutions)
    key = rank_key(ctx)
    ranking = sorted((s for s in ranking if s.grip is not None), key=lambda s: key(s.grip)) + [
        s for s in ranking if s.grip is None]
    return SearchOutcome(tuple(ranking), stats, others)
