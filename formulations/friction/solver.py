"""Grasps with friction (issue 12): two (parallel jaw), three or four contacts with Coulomb friction μ,
maximising the Ferrari–Canny ε (L1 or L∞) of the primitive wrenches, optimal and certified.

Pipeline: candidate edge tuples (or the user's contacts) → branch and bound over fraction boxes
(:mod:`.bnb`, rigorous first- and second-order upper bounds (:mod:`.second_order`), exact ε at box
centres) → Ipopt on the epigraph NLP from the best
box (:mod:`.nlp`, through the backend) → the NLP's grip valued by qhull becomes the incumbent → the
branch and bound proves it (bracket ``lower = qhull ε at the grip ≤ max ε ≤ upper``); if the proof
meets a better box centre, the NLP starts again from there.  Two contacts
are also cross-checked by Nguyen's theorem and, for L1, by the bisection certificate of the edge pair.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import combinations, combinations_with_replacement

import numpy as np

from optigrip.formulations.agreement import BISECTION_SCALE, BRACKET_RTOL, EPSILON_UNIT, above, agree, below
from optigrip.formulations.backend import Instance, Solution
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.epigraph import SymbolicNLP
from optigrip.formulations.force_closure.certificate import tetra_faces
from optigrip.formulations.forces.beside import friction_required
from optigrip.formulations.friction import bnb
from optigrip.formulations.friction.extras import Bracket, ContactCone, FrictionExtras, RankedTuple
from optigrip.formulations.friction.geometry import Grip, contact, epsilon_qhull, make_grip, nguyen_closure
from optigrip.formulations.friction.nlp import N_WIDTH, rows_nlp, support_choice, tetra_nlp
from optigrip.formulations.friction.ranking import rank as ranked_tuples
from optigrip.formulations.friction.spec import torque_weight
from optigrip.formulations.search import SearchContext
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo
from optigrip.models.spec import Problem
from optigrip.models.wrench import TorqueWeight

#: Relative optimality gap the bracket must reach (issue 12; the shared agreement definition's).
GAP_TOL = BRACKET_RTOL
#: Branch-and-bound tolerances: a coarse pass to find the basin, then the proof.
RTOL_COARSE, RTOL_PROOF = 1e-3, 8e-7
MAX_NODES = 400_000
#: The relative bracket every ranked runner-up is certified to (the optimum keeps ``GAP_TOL``).
RANK_RTOL = 1e-4
#: Two contacts, L1: the exact bisection certificate takes over from the bound after this many nodes.
MAX_NODES_PAIR = 40_000
#: Which bound proves the answer: "second" (:mod:`.second_order`, the default) or "first" (the first-order
#: bound alone, as built before; kept for the benchmark's comparison).
BOUND = "second"


@dataclass(frozen=True)
class Setup:
    """The problem in numbers: candidates, μ, λ, quality, jaw limit."""

    edges: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    mu: float
    lam: float
    quality: str
    max_width: float | None
    fixed: tuple[bool, ...] | None


def setup(problem: Problem) -> Setup:
    spec, poly = problem.spec, problem.polygon
    k, mu = spec.n_contacts, float(spec.friction)
    lam = torque_weight(spec, poly, problem.center)
    if spec.fingers is not None:
        cs = [contact(poly, f.edge, spec.margin, f.at) for f in spec.fingers]
        edges = np.array([[f.edge for f in spec.fingers]])
        lo, hi = np.array([[c.lo for c in cs]]), np.array([[c.hi for c in cs]])
        fixed = tuple(f.at is not None for f in spec.fingers)
    else:
        room = [e for e in range(poly.n) if poly.fraction_interval(e, spec.margin) is not None]
        tuples = (list(combinations(room, 2)) if k == 2 else
                  [c for c in combinations_with_replacement(room, k) if len(set(c)) >= 2])
        edges = np.array(tuples, dtype=int).reshape(-1, k)
        box = {e: poly.fraction_interval(e, spec.margin) for e in room}
        lo = np.array([[box[e][0] for e in t] for t in tuples]).reshape(-1, k)
        hi = np.array([[box[e][1] for e in t] for t in tuples]).reshape(-1, k)
        fixed = None
    return Setup(edges, lo, hi, mu, lam, spec.quality, spec.max_width, fixed)


def grip_of(problem: Problem, st: Setup, cid: int) -> Grip:
    poly, margin = problem.polygon, problem.spec.margin
    cs = []
    for j, e in enumerate(st.edges[cid]):
        c = contact(poly, int(e), margin)
        cs.append(type(c)(c.edge, c.normal, c.tangent, c.start, c.vector, float(st.lo[cid, j]), float(st.hi[cid, j])))
    return make_grip(cs, st.mu, st.lam, problem.center)


# --- NLP ----------------------------------------------------------------------------------------------
def _width_params(grip: Grip, max_width: float | None) -> np.ndarray:
    c0, c1 = grip.contacts
    on = 0.0 if max_width is None else 1.0
    return np.r_[c0.start, c0.vector, c1.start, c1.vector, (max_width or 0.0) ** 2, on]


def structure(grip: Grip, quality: str) -> SymbolicNLP:
    return tetra_nlp() if grip.k == 2 and quality == "l1" and grip.per == 2 else rows_nlp(grip.k, grip.per, quality)


def instance(grip: Grip, quality: str, max_width: float | None, at0) -> Instance:
    """Parameters and start for the grip's NLP structure (orientation / support choices taken at ``at0``)."""
    at0 = np.clip(np.asarray(at0, dtype=float), grip.lo, grip.hi)
    W = grip.wrenches(at0)
    base = np.r_[grip.D.ravel(), grip.Z0, grip.Z1]
    if structure(grip, quality) is tetra_nlp():
        nrm, det = tetra_faces(W)
        s = 1.0 if det.sum() >= 0 else -1.0
        p = np.r_[base, _width_params(grip, max_width), s]
        t0 = float(np.min(s * det / np.linalg.norm(nrm, axis=1)))
    else:
        p = np.r_[base, support_choice(W, quality, grip.per).ravel()]
        if grip.k == 2:
            p = np.r_[p, _width_params(grip, max_width)]
        t0 = bnb.epsilon_at(grip, at0, quality)
    return Instance(p=p, x0=np.r_[at0, t0], lbx=np.r_[grip.lo, -np.inf], ubx=np.r_[grip.hi, np.inf])


def polish(grip: Grip, quality: str, max_width: float | None, at0, solver: str, options=None,
           max_updates: int = 8) -> tuple[Solution | None, np.ndarray, tuple[Solution, ...], int]:
    """Ipopt from ``at0``; for the facet-row NLP, re-choose the support points at the answer and re-solve
    until they are stable.  Returns (the answer of best qhull ε, its fractions, all solves, facet updates):
    a re-solve whose answer is worse than the previous one (a stale choice can walk the NLP off to a
    flat grip, ε = 0) ends the updates, and the better answer is kept."""
    nlp = structure(grip, quality)
    at, sols = np.asarray(at0, dtype=float), []
    best: tuple[float, Solution, np.ndarray, int] | None = None
    for update in range(max_updates):
        inst = instance(grip, quality, max_width, at)
        sol = nlp_solve(nlp, inst, solver, options)
        sols.append(sol)
        if not sol.ok:
            return (sol, at, tuple(sols), update) if best is None else (best[1], best[2], tuple(sols), best[3])
        at = np.clip(sol.x[:grip.k], grip.lo, grip.hi)
        q = epsilon_qhull(grip.wrenches(at), quality, grip.per) if _width_ok(grip, at, max_width) else -np.inf
        if best is not None and below(q, best[0], GAP_TOL, EPSILON_UNIT):  # round-off is no step back
            return best[1], best[2], tuple(sols), best[3]
        best = (q, sol, at, update)
        if nlp is tetra_nlp() or np.array_equal(support_choice(grip.wrenches(at), quality, grip.per),
                                                inst.p[4 * grip.m:4 * grip.m + inst.p.size - 4 * grip.m
                                                       - (N_WIDTH if grip.k == 2 else 0)].reshape(-1, grip.m)):
            return sol, at, tuple(sols), update
    return best[1], best[2], tuple(sols), max_updates


# --- solve ---------------------------------------------------------------------------------------------
def _fingers(problem: Problem, grip: Grip, at, fixed) -> tuple[Finger, ...]:
    g = np.asarray(problem.center, dtype=float)
    cones = grip.cone_edges()
    out = []
    for j, (c, a) in enumerate(zip(grip.contacts, at)):
        p = c.point(a)
        tau = float((p - g)[0] * c.normal[1] - (p - g)[1] * c.normal[0])
        extras = ContactCone(tuple(tuple(map(float, e)) for e in cones[j]), bool(fixed[j]) if fixed else False)
        out.append(Finger(c.edge, None, float(a), tuple(map(float, p)), tuple(map(float, c.normal)), tau, None,
                          extras=extras))
    return tuple(out)


def _width_ok(grip: Grip, at, max_width) -> bool:
    if max_width is None:
        return True
    p = grip.points(at)
    return bool(np.linalg.norm(p[0] - p[1]) <= max_width * (1 + 1e-9))


def _certify_open(problem, st: Setup, state: bnb.State, tried: dict, solves: list, settings):
    """Two contacts, L1: bracket every edge pair the branch and bound left open by the exact bisection
    certificate (best bound first); a pair that beats the incumbent is polished by the NLP."""
    from optigrip.formulations.friction.certificate import certify_pair
    cand_up = state.candidate_upper()
    best = max((v[3] for v in tried.values() if v[5]), default=state.best_value)
    closed_up = np.where(cand_up <= best * (1 + GAP_TOL), cand_up, -np.inf)
    certified = {}
    for cid in np.argsort(-cand_up):
        if cand_up[cid] <= best * (1 + GAP_TOL):
            break
        grip = grip_of(problem, st, int(cid))
        cert = certify_pair(grip, st.max_width)
        certified[int(cid)] = cert
        if cert["lower"] is not None and cert["lower"] > best * (1 + GAP_TOL):
            sol, at, sols, updates = polish(grip, st.quality, st.max_width, cert["witness"], settings.solver,
                                            settings.options)
            solves = solves + list(sols)
            ok = sol.ok and _width_ok(grip, at, st.max_width)
            q = epsilon_qhull(grip.wrenches(at), st.quality, grip.per) if ok else None
            tried = {**tried, int(cid): (grip, sol, at, q, updates, ok)}
            if ok:
                best = max(best, q)
    uppers = [c["upper"] for c in certified.values() if c["upper"] is not None]
    upper = float(max([closed_up.max(initial=-np.inf), best] + uppers))
    return upper, certified, tried, solves


def solve(problem: Problem, settings) -> Result:
    """Solve a friction-grasp problem and bracket its answer (the family contract)."""
    st = setup(problem)
    name, sense = objective_for(problem.kind)
    k = st.edges.shape[1]
    lam = TorqueWeight.of(problem.spec.torque_weight, problem.polygon, problem.center, st.lam)
    base_extra = FrictionExtras(st.mu, lam, st.quality, k, st.max_width)
    info0 = SolverInfo(settings.solver, "not solved", 0, 0.0, 0)
    if st.mu == 0 and k < 4:
        check = Check("wrench-count", 0.0, True, {"reason": f"at μ = 0, {k} contacts give {k} wrenches; fewer than "
                                                             "4 cannot surround the origin of the 3-D wrench space"})
        return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check, info0,
                      base_extra)
    batch = bnb.make_batch(problem.polygon, problem.center, st.edges, st.lo, st.hi, st.mu, st.lam, st.quality,
                           st.max_width)
    budget = MAX_NODES_PAIR if k == 2 and st.quality == "l1" else MAX_NODES
    closure_floor = 1e-9  # ε at or below it is no closure (ε's unit scale is 1: unit force components)
    state = bnb.refine(batch, bnb.start(batch), RTOL_COARSE, budget, second=BOUND == "second", floor=closure_floor)
    solves: list[Solution] = []
    if state.best_value <= closure_floor:
        state = bnb.refine(batch, state, RTOL_PROOF, MAX_NODES, second=BOUND == "second", floor=closure_floor)
        up = state.upper()
        proven = up <= closure_floor
        check = Check("branch-and-bound", up, proven, {"upper": up, "reason": "no grip reaches force closure"
                                                       if proven else "no closure grip found, none ruled out"})
        return Result(problem.name, problem.kind, "infeasible" if proven else "failed", Objective(name, sense, None),
                      (), check, info0, base_extra)
    tried: dict[int, tuple] = {}
    for _ in range(4):  # NLP on the best candidate; re-prove; again if the proof found a better candidate
        cid = state.best_cid
        if cid in tried and (not tried[cid][5] or tried[cid][3] >= state.best_value):
            break  # the NLP's grip of this candidate is already the best known point
        grip = grip_of(problem, st, cid)
        sol, at, sols, updates = polish(grip, st.quality, st.max_width, state.best_at, settings.solver,
                                        settings.options)
        solves += sols
        ok = sol is not None and sol.ok and _width_ok(grip, at, st.max_width)
        q = epsilon_qhull(grip.wrenches(at), st.quality, grip.per) if ok else None
        if cid not in tried or (ok and (not tried[cid][5] or q > tried[cid][3])):
            tried[cid] = (grip, sol, at, q, updates, ok)
        if ok:
            state = bnb.with_incumbent(state, q, cid, at)
        state = bnb.refine(batch, state, RTOL_PROOF, budget, second=BOUND == "second")
    upper, certified = state.upper(), {}
    if k == 2 and st.quality == "l1" and upper > state.best_value * (1 + GAP_TOL):
        # the bound did not close in budget (a jaw limit cuts the boxes): certify the open pairs exactly
        upper, certified, tried, solves = _certify_open(problem, st, state, tried, solves, settings)
    # the reported grip: the best NLP answer (valued by qhull)
    good = {c: v for c, v in tried.items() if v[5]}
    cid = max(good, key=lambda c: good[c][3]) if good else state.best_cid
    grip, sol, at, q, updates, ok = tried.get(cid, (grip_of(problem, st, cid), None, state.best_at, None, 0, False))
    # without a valid NLP grip the bracket's lower end is the best feasible box centre (never a grip that
    # breaks the jaw limit, whose ε may exceed the upper bound)
    lower = q if ok else float(state.best_value)
    nlp_value = float(sol.x[-1]) if ok else None
    # never report worse than the certified incumbent: when every NLP answer lies below the best grip the
    # branch and bound evaluated (a start at a box corner can fall to a flat grip, ε = 0), that grip is the
    # answer, valued by qhull and checked against the branch and bound's own exact ε there
    from_centre = state.best_at is not None and state.best_value > closure_floor and (
        not ok or above(state.best_value, q, GAP_TOL, EPSILON_UNIT))
    if from_centre:
        cid, at = state.best_cid, np.asarray(state.best_at, dtype=float)
        grip = grip_of(problem, st, cid)
        q = epsilon_qhull(grip.wrenches(at), st.quality, grip.per)
        ok = _width_ok(grip, at, st.max_width) and q > closure_floor
        lower = q if ok else float(state.best_value)
        nlp_value, updates = None, 0
    gap = (upper - lower) / max(abs(lower), 1e-12)
    details = {"lower": lower, "upper": upper, "gap": gap, "qhull": q, "nlp": nlp_value, "facet_updates": updates,
               "pairs_certified_by_bisection": len(certified),
               "bnb_nodes": state.evaluated, "bnb_rounds": state.rounds, "bnb_best_centre": state.best_value,
               "bnb_bound": f"{BOUND}-order"}
    details["grip_from"] = "branch-and-bound centre" if from_centre else "nlp"
    method = "qhull+branch-and-bound"
    agrees = ok and agree(float(state.best_value) if from_centre else nlp_value, q, BRACKET_RTOL,
                          EPSILON_UNIT) and gap <= GAP_TOL
    if k == 2:
        ng = nguyen_closure(grip, at)
        details["nguyen_closure"] = ng
        agrees = agrees and ng == (lower > closure_floor)
        method += "+nguyen"
        if st.quality == "l1":
            from optigrip.formulations.friction.certificate import certify_pair
            cert = certify_pair(grip, st.max_width)
            details["bisection_certificate"] = {kk: cert[kk] for kk in ("lower", "upper", "orientation", "steps")}
            if cert["upper"] is not None:
                agrees = agrees and not above(cert["lower"], lower, BRACKET_RTOL, BISECTION_SCALE) and not above(
                    lower, cert["upper"], BRACKET_RTOL, BISECTION_SCALE)
            method += "+bisection"
    ctx = SearchContext.from_settings(settings, label="friction ranking", rtol=GAP_TOL)
    cand_up = state.candidate_upper()
    best = (int(cid), float(lower), float(max(cand_up[cid], lower))) if ok else None

    def polish_tuple(c: int, at0):
        g = grip_of(problem, st, c)
        s_, a_, sols_, _ = polish(g, st.quality, st.max_width, at0, settings.solver, settings.options)
        if s_ is None or not s_.ok or not _width_ok(g, a_, st.max_width):
            return None
        return epsilon_qhull(g.wrenches(a_), st.quality, g.per), a_, len(sols_)

    rows, rstats, ranked_ok, spent = ranked_tuples(batch, state, best, ctx, rtol=RANK_RTOL, budget=budget,
                                                   floor=closure_floor, second=BOUND == "second",
                                                   polish=polish_tuple)
    ranking = tuple(RankedTuple(r + 1, tuple(st.edges[x.cid].tolist()), x.value, x.upper) for r, x in enumerate(rows))
    details["ranking"] = {"top": max(settings.top, 1), "kth": rstats.kth, "best_discarded_bound": rstats.best_discarded,
                          "certified": ranked_ok, "exhaustive": rstats.exhaustive, "tuples_certified": rstats.solved,
                          "tuples_proved_out": rstats.proved, "tuples_pruned": rstats.pruned,
                          "tuples_refined": rstats.refined, **spent}
    check = Check(method, lower, bool(agrees), details)
    W = grip.wrenches(at)
    extra = replace(base_extra, edges=tuple(st.edges[cid].tolist()), wrenches=tuple(tuple(map(float, w)) for w in W),
                    bracket=Bracket(lower, upper, gap), ranking=ranking)
    n_solves = len(solves)
    last = sol if sol is not None and not from_centre else (solves[-1] if solves else None)
    info = SolverInfo(settings.solver, last.raw_status if last is not None else "not solved",
                      sum(s.iterations for s in solves), sum(s.seconds for s in solves), n_solves)
    stats = SearchStats(candidates=len(st.edges), pruned_by_bound=len(st.edges) - len(tried), solved=len(tried),
                        failed=sum(not v[5] for v in tried.values()), bound_gap=upper - lower)
    status = "optimal" if ok else "failed"
    fingers = _fingers(problem, grip, at, st.fixed)
    extra = replace(extra, friction_required=friction_required(fingers, problem.center) if ok else None)
    return Result(problem.name, problem.kind, status, Objective(name, sense, lower if ok else None),
                  fingers, check, info, extra, search=stats)


def nlps(problem: Problem) -> list[tuple[SymbolicNLP, Instance]]:
    """The compiled structure of this problem's contact count and a representative instance."""
    st = setup(problem)
    grip = grip_of(problem, st, 0)
    at0 = 0.5 * (grip.lo + grip.hi)
    return [(structure(grip, st.quality), instance(grip, st.quality, st.max_width, at0))]
