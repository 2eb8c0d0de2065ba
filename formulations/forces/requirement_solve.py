"""``friction-requirement`` solved: fixed contacts (bisection, closed form, NLP, certificate) or the search
over placements on the shared best-first driver (:mod:`optigrip.formulations.search`), into a result."""
from __future__ import annotations

import time

import numpy as np

from optigrip.formulations.agreement import BRACKET_RTOL, RTOL, agree
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.forces import placement as pl
from optigrip.formulations.forces.contacts import Contacts, cross2, from_fingers, on_edges
from optigrip.formulations.forces.extras import ContactCone, RankedPlacement, RequirementExtras
from optigrip.formulations.forces.fixed import (
    MU_SCALE,
    check_of,
    epsilon_curve,
    internal_force,
    polish_fixed,
    req_instance,
    req_params,
)
from optigrip.formulations.forces.nlp import requirement_nlp
from optigrip.formulations.forces.requirement import requirement
from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo
from optigrip.models.wrench import TorqueWeight

NAME, SENSE = "friction_required", "min"


def torque_weight(problem) -> float:
    """The λ of the ε curve: ``auto`` = 1/ρ (ρ the largest distance from G to a vertex), or the number."""
    tw = problem.spec.torque_weight
    if tw != "auto":
        return float(tw)
    return 1.0 / float(np.max(np.linalg.norm(problem.polygon.vertices - problem.center, axis=1)))


def fingers_of(contacts: Contacts, mu: float | None) -> tuple[Finger, ...]:
    """The contacts as result fingers (direction: the inward normal) with their cones at μ* (or own μ)."""
    out = []
    cones = contacts.cone_edges(mu) if mu is not None and np.isfinite(mu) else None
    for i in range(contacts.k):
        p, n = contacts.points[i], contacts.normals[i]
        own = contacts.friction[i]
        coef = own if own is not None else (mu if mu is not None and np.isfinite(mu) else None)
        cone = None if cones is None else tuple(tuple(map(float, e)) for e in cones[i])
        out.append(Finger(contacts.edges[i], None, contacts.at[i], tuple(map(float, p)), tuple(map(float, n)),
                          float(cross2(p - contacts.center, n)), None,
                          extras=ContactCone(coef, own is not None, cone)))
    return tuple(out)


def _result(problem, contacts, req, sol, extras_kw, method_extra="", search=None, extra_ok=True,
            extra_details=None, bound=None) -> Result:
    nlp_mu = float(sol.x[-1]) if sol is not None and sol.ok else None
    ok, details, method = check_of(req, nlp_mu, sol is not None and sol.ok)
    details.update(extra_details or {})
    finite = bool(np.isfinite(req.mu))
    lam = torque_weight(problem)
    mu_top = float(problem.spec.friction)
    ex = RequirementExtras(
        torque_weight=TorqueWeight.of(problem.spec.torque_weight, problem.polygon, problem.center, lam),
        friction=mu_top, contacts=contacts.k, friction_required=req.mu if finite else None,
        holds=bool(finite and req.mu < mu_top), bracket=(req.lower, req.upper), closed_form=req.closed_form,
        certificate=req.certificate, epsilon_curve=epsilon_curve(contacts, req.mu, mu_top, lam), **extras_kw)
    if finite:  # the value is the certified μ* of the reported grip (closure holds there), the NLP's beside it
        status, value = ("optimal" if nlp_mu is not None else "failed"), req.mu
    else:
        status, value = ("infeasible" if req.certificate["holds"] else "failed"), None
    bound = (req.lower if bound is None else bound) if finite else None
    check = Check(method + method_extra, req.mu if finite else None, bool(ok and extra_ok), details)
    info = SolverInfo("ipopt" if sol is None else sol.solver, "not solved" if sol is None else sol.raw_status,
                      0 if sol is None else sol.iterations, 0.0 if sol is None else sol.seconds, int(sol is not None))
    name, sense = objective_for(problem.kind)
    return Result(problem.name, problem.kind, status, Objective(name, sense, value, bound),
                  fingers_of(contacts, req.mu), check, info, ex, search=search)


def solve_fixed(problem, settings) -> Result:
    """Fixed contacts: μ*, its certificate, the NLP from the LP's internal force, the ε curve."""
    spec = problem.spec
    contacts = from_fingers(problem.polygon, problem.center, spec.fingers)
    req = requirement(contacts)
    sol = None
    if np.isfinite(req.mu):
        sol = polish_fixed(contacts, max(req.mu * 1.5, 0.05), settings.solver, settings.options)
    return _result(problem, contacts, req, sol, {"edges": contacts.edges})


# --- search ----------------------------------------------------------------------------------------------
def _scale(problem) -> float:
    return float(problem.polygon.size)


def _bounds(tps, k: int, max_width, scale):
    if k == 2:
        return np.array([pl.pair_minimum(tp, max_width, scale)[0] for tp in tps])
    return np.array([pl.gap_bound(tp) for tp in tps])


def _solve_tuple(problem, tp, k, max_width, scale, lam, bound):
    """``(μ, fractions, steps)`` of one tuple: the closed form (pairs) or the LP bisection."""
    if k == 2:
        mu, u = pl.pair_minimum(tp, max_width, scale)
        if u is None:
            return float("inf"), None, 1
        at = pl.realise_pair(tp, u, max_width, scale)
        return (mu, at, 1) if at is not None else (mu, None, 1)
    mu, x, steps = pl.tuple_minimum(tp, problem.center, lam, bound)
    return mu, (None if x is None else pl.placement_of(tp, x)), steps


def polish_box(problem, tp, at, mu0, settings):
    """Ipopt on the requirement NLP over the tuple's whole fraction box, from the realised grip."""
    k = len(tp.edges)
    contacts = on_edges(problem.polygon, problem.center, tp.edges, at)
    f0 = internal_force(contacts, max(mu0 * 1.5, 0.05))
    p = req_params(contacts, starts=tp.S, vectors=tp.V, lo=tp.lo, hi=tp.hi)
    inst = req_instance(contacts, p, f0[:k], f0[k:], np.asarray(at) * f0[:k], max(mu0 * 1.5, 0.05))
    sol = nlp_solve(requirement_nlp(k), inst, settings.solver, settings.options)
    if not sol.ok:
        return sol, None
    fn, g = sol.x[:k], sol.x[2 * k:3 * k]
    at_nlp = np.where(fn > 1e-9, g / np.where(fn > 1e-9, fn, 1.0), np.asarray(at))
    return sol, np.clip(at_nlp, tp.lo, tp.hi)


def solve_search(problem, settings) -> Result:
    """The placement needing the least friction: tuples ranked by bound, best first on the driver."""
    t0 = time.perf_counter()
    spec, poly = problem.spec, problem.polygon
    k = spec.n_contacts
    edges = None if spec.fingers is None else [f.edge for f in spec.fingers]
    tps = pl.tuples(poly, k, spec.margin, edges)
    scale = _scale(problem)
    lam = 1.0 / scale
    bounds = _bounds(tps, k, spec.max_width, scale)

    def solve(picks):
        out = []
        for pk in picks:
            tp = tps[pk.item]
            mu, at, steps = _solve_tuple(problem, tp, k, spec.max_width, scale, lam, pk.bound)
            if not np.isfinite(mu):
                out.append(Solved(None, status="proved", payload=(tp, None, steps)))
            elif at is None:
                out.append(Solved(None, status="failed", payload=(tp, None, steps)))
            else:
                out.append(Solved(mu, payload=(tp, at, steps)))
        return out
    ctx = SearchContext.from_settings(settings, label="friction-requirement search")
    finite = np.isfinite(bounds)
    blocks = [Block(np.flatnonzero(finite), bounds[finite])] if finite.any() else []
    outcome = best_first(blocks, solve, ctx, sense="min")
    st = outcome.stats
    stats = SearchStats(candidates=len(tps), pruned_by_bound=st.pruned + int((~finite).sum()), solved=st.solved,
                        failed=st.failed, seconds=time.perf_counter() - t0, bound_gap=st.gap,
                        exhaustive=st.exhaustive)
    ranking = tuple(RankedPlacement(r + 1, s.payload[0].edges, float(s.value), float(pk.bound))
                    for r, (pk, s) in enumerate(outcome.top))
    base = {"max_width": spec.max_width, "ranking": ranking}
    if not outcome.top:
        return _no_placement(problem, tps, bounds, stats, base)
    pk, best = outcome.top[0]
    tp, at, _ = best.payload
    sol, at_nlp = polish_box(problem, tp, at, float(best.value), settings)
    # the reported grip: the NLP's if it needs no more friction than the exact tuple minimum, else the LP's
    grip_at = at  # pairs: the closed form's own placement (exact); tuples: the NLP's when it is no worse
    if at_nlp is not None and k > 2:
        c_nlp = on_edges(poly, problem.center, tp.edges, at_nlp)
        if requirement(c_nlp).mu <= float(best.value) * (1 + RTOL) + RTOL * MU_SCALE:
            grip_at = at_nlp
    contacts = on_edges(poly, problem.center, tp.edges, grip_at)
    req = requirement(contacts)
    width_ok = spec.max_width is None or bool(
        np.linalg.norm(contacts.points[0] - contacts.points[1]) <= spec.max_width * (1 + 1e-9))
    tuple_mu = float(best.value)
    grip_ok = bool(np.isfinite(req.mu) and agree(req.mu, tuple_mu, BRACKET_RTOL if k == 2 else RTOL, MU_SCALE))
    details = {"tuple_minimum": tuple_mu, "grip_matches_tuple_minimum": grip_ok, "jaw_width_ok": width_ok,
               "search_certified": st.certified, "best_discarded_bound": st.best_discarded,
               "kth_value": st.kth, "method_tuple": "nguyen-over-pair" if k == 2 else "lp-bisection-over-box"}
    # a lower bound on every placement's μ*: the best tuple's own minimum, or a discarded tuple's bound
    lower = min(tuple_mu, st.best_discarded) if st.best_discarded is not None else tuple_mu
    return _result(problem, contacts, req, sol, {**base, "edges": tp.edges}, "+search", stats,
                   extra_ok=grip_ok and width_ok and st.certified, extra_details=details, bound=lower)


def _no_placement(problem, tps, bounds, stats, base) -> Result:
    name, sense = objective_for(problem.kind)
    lam = TorqueWeight.of(problem.spec.torque_weight, problem.polygon, problem.center, torque_weight(problem))
    ex = RequirementExtras(friction=float(problem.spec.friction), torque_weight=lam,
                           contacts=problem.spec.n_contacts, friction_required=None, holds=False,
                           bracket=(None, None), closed_form=None, certificate={}, **base)
    why = "every edge tuple's exact least μ is infinite (no placement closes for any μ)"
    check = Check("search", None, True, {"reason": why, "bounds_infinite": int((~np.isfinite(bounds)).sum())})
    return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check,
                  SolverInfo("ipopt", "not solved", 0, 0.0, 0), ex, search=stats)
