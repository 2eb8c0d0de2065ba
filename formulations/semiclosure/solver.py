"""Form semiclosure (paper 000 §3; docs/theory.md §3.2): four frictionless fingers on edges minimising the
worst-case total (L1) or largest (L-infinity) finger force against a unit force through G.

Pipeline: sign-test LP per quadruple and orientation -> epigraph NLP (``nlp``) -> best grip mapped back
to edges, fractions, points, torques -> three independent cross-checks: the bisection certificate
(``certificate``), the primal game by LP at the returned grip (``primal``) and, for triangles, the
closed form (``closed_form``).
"""
from __future__ import annotations

import time

import numpy as np

from optigrip.formulations.agreement import RTOL, agree, below
from optigrip.formulations.backend import Instance
from optigrip.formulations.search import SearchContext
from optigrip.formulations.semiclosure import (
    bounds,
    certificate,
    closed_form,
    primal,
    pruned,
    search_check,
    through_g,
)
from optigrip.formulations.semiclosure import nlp as formulation
from optigrip.formulations.semiclosure.extras import (
    QuadrupleCounts,
    RankedQuadruple,
    SemiclosureExtras,
    SemiclosureGrip,
)
from optigrip.formulations.semiclosure.search import Outcome, admissible, edge_sets, prove_infeasible, quadruple, search
from optigrip.models.closure import closure_lp
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo


def nlps(problem):
    """The compiled structure of the problem's objective and one representative instance (the first
    candidate quadruple, started at its closure witness when it has one)."""
    objective = problem.spec.objective
    margin = problem.spec.margin if admissible(problem.polygon, problem.spec.margin) else 0.0
    es = (edge_sets(problem.polygon, problem.spec.edges, margin) or [(0, 0, 0, 0)])[0]
    quad = quadruple(problem.polygon, problem.center, es, margin)
    test = closure_lp(quad.lines)
    lo, hi = (np.array([getattr(ln, k) for ln in quad.lines]) for k in ("lo", "hi"))
    at0 = test.witness if test.feasible else 0.5 * (lo + hi)
    tau = [np.array([ln.torque(a) for ln, a in zip(quad.lines, at)]) for at in (lo, hi, at0)]
    p = formulation.parameters(quad.directions, np.minimum(tau[0], tau[1]), np.maximum(tau[0], tau[1]),
                               test.orientation)
    inst: Instance = formulation.instance(objective, p, tau[2])
    return [(formulation.build(objective), inst)]


def _flat_values(quad, objective: str) -> list[float]:
    """The flat grips, three or four fingers at G's projections (the grips the bisection cannot see: its
    normalisation ``sum D = 1`` excludes flat tetrahedra), priced by their closed form
    (:mod:`.through_g`, tested against the primal game); the reported grip is priced by the primal game."""
    lo, hi = (np.minimum(*quad.torque_box), np.maximum(*quad.torque_box))
    return [v for v, _ in through_g.candidates(quad.directions, lo, hi, objective)]


def _certify(outcome: Outcome, objective: str) -> certificate.Certificate | None:
    """Global bracket for one quadruple: the bisection over both closure orientations, and the flat grips."""
    q = outcome.quad
    lo, hi = q.torque_box
    certs = [certificate.certify(q.directions, lo, hi, s, objective)
             for s, test in zip((1, -1), outcome.tests) if test.feasible]
    best = min(certs, key=lambda c: c.upper, default=None)
    flat = min(_flat_values(q, objective), default=np.inf)
    if best is not None and flat >= best.lower:
        return best
    if not np.isfinite(flat):
        return best
    return certificate.Certificate(lower=flat, upper=flat, torques=None, steps=0 if best is None else best.steps,
                                   status="converged")


def _solver_info(outcomes, solver: str, best: Outcome | None) -> SolverInfo:
    sols = [s for o in outcomes for s in o.solutions]
    raw = best.grip.raw_status if best is not None and best.grip is not None else "none"
    return SolverInfo(solver, raw, sum(s.iterations for s in sols), sum(s.seconds for s in sols), len(sols))


def _exhaustive_bounds(outcomes, objective: str) -> list[float]:
    """The box bound of each solved quadruple (to decide which runners-up need an SOCP proof)."""
    if not outcomes:
        return []
    d = np.array([o.quad.directions for o in outcomes])
    lo = np.array([np.minimum(*o.quad.torque_box) for o in outcomes])
    hi = np.array([np.maximum(*o.quad.torque_box) for o in outcomes])
    return [float(v) for v in bounds.box_bound(d, lo, hi, objective)[0]]


def _run_search(problem, settings):
    """``(outcomes, ranked, stats dict, proof pieces)`` of the pruned search or of the exhaustive one."""
    spec, poly, G, objective = problem.spec, problem.polygon, problem.center, problem.spec.objective
    if spec.edges is None and not settings.exhaustive:
        pr = pruned.search_pruned(poly, G, objective, settings.solver, settings.options, spec.margin,
                                  SearchContext.from_settings(settings, label="semiclosure: candidate quadruples"))
        return pr.outcomes, pr.ranked, pr, ()
    found = search(poly, G, objective, settings.solver, settings.options, spec.edges, spec.margin, settings.progress)
    return found.outcomes, found.ranked, None, found.skipped


def _search_proof(problem, settings, outcomes, ranked, pr, skipped, answer, t0) -> tuple[SearchStats, dict, bool]:
    """Why no discarded or failed candidate beats ``answer``: the pruned stages' certificates
    re-verified independently (:mod:`.search_check`), the runners-up proven by SOCP, the failures."""
    spec, objective = problem.spec, problem.spec.objective
    failed = [o for o in outcomes if o.failed]
    details: dict = {"exhaustive": pr is None}
    ok = True
    if pr is not None:
        verified, least = {}, np.inf
        for st in pr.stages:
            bad, lo = search_check.verify_stage(problem.polygon.vertices, problem.center, spec.margin, st.quads,
                                                st.witnesses, st.cells, objective, answer)
            verified[st.name] = {"pruned": len(st.quads), "violations": bad}
            least = min(least, lo)
            ok = ok and bad == 0
        bad = search_check.verify_no_closure(problem.polygon.vertices, problem.center, spec.margin, pr.no_closure)
        verified["no-closure"] = {"pruned": len(pr.no_closure), "violations": bad}
        ok = ok and bad == 0 and pr.flat_incumbent >= answer * (1 - 1e-9)  # flat grips priced by the incumbent
        proven, unproven = list(pr.proven_at_answer), list(pr.unproven)
        details.update({"candidates": pr.candidates, "pruned_by_stage": verified,
                        "pruned_by_socp": len(pr.socp_pruned), "least_pruned_bound": least,
                        "bound_gap_at_stop": pr.bound_gap, "ranking": {
                            k: pr.notes.get(k) for k in ("top", "kth", "stage_threshold", "ranking_certified")}})
        candidates, n_pruned = pr.candidates, pr.pruned_by_bound
        gap = float(answer - least) if np.isfinite(least) and np.isfinite(answer) else None
    else:
        lbs = _exhaustive_bounds(list(outcomes), objective) if len(outcomes) > 1 else [np.inf] * len(outcomes)
        proven, unproven = pruned.prove_runners_up(outcomes, lbs, answer, objective)
        candidates, n_pruned, gap = len(outcomes) + len(skipped), 0, None
        details.update({"candidates": candidates, "skipped_no_positive_span": len(skipped)})
    names = tuple(f"edges {list(e)}: not proven unable to beat the answer" for e in unproven)
    ok = ok and not unproven
    details.update({"solved": len(outcomes), "failed": len(failed), "runners_up_proven_by_socp": len(proven),
                    "unproven": [list(e) for e in unproven], "proof": (
                        "every quadruple is pruned by a dual certificate of the torque-box relaxation "
                        "(F >= |p| / g, re-verified from the raw geometry), pruned by the sign test (no strict closure "
                        "in the torque box, re-verified at its corners; flat grips priced by the best flat grip), "
                        "pruned by the certificate's SOCP at t = incumbent, or solved; solved runners-up below the "
                        "answer are proven by the SOCP at t = answer" if pr is not None else
                        "every quadruple solved; runners-up whose box bound is below the answer are proven by "
                        "the certificate's SOCP at t = answer")})
    stats = SearchStats(candidates=candidates, pruned_by_bound=n_pruned, solved=len(outcomes), failed=len(failed),
                        seconds=time.perf_counter() - t0, bound_gap=gap, exhaustive=pr is None,
                        failed_candidates=names)
    return stats, details, ok


def solve(problem, settings) -> Result:
    """Search (or solve the fixed ``edges``), cross-check and report in the user's terms."""
    spec, poly, G = problem.spec, problem.polygon, problem.center
    objective = spec.objective
    name, sense = objective_for("semiclosure", objective)
    t_start = time.perf_counter()
    outcomes, ranked, pr, skipped = _run_search(problem, settings)
    info = _solver_info(outcomes, settings.solver, ranked[0] if ranked else None)
    failures = [o for o in outcomes if o.failed]
    n_cand = pr.candidates if pr is not None else len(outcomes) + len(skipped)
    counts = QuadrupleCounts(n_cand, len(skipped), sum(o.feasible for o in outcomes), len(ranked), len(failures))

    if n_cand == 0:  # a margin leaves fewer than three edges with room for a contact
        room = admissible(poly, spec.margin)
        check = Check("margin", None, True,
                      {"proof": f"margin {spec.margin} leaves room on {len(room)} edge(s) {room}; four fingers "
                                "need at least three distinct edges (docs/theory.md §3.2)", "admissible_edges": room})
        stats = SearchStats(0, 0, 0, seconds=time.perf_counter() - t_start, exhaustive=pr is None)
        return Result(problem.name, "semiclosure", "infeasible", Objective(name, sense, None), (), check, info,
                      SemiclosureExtras(counts, ranking=()), search=stats)
    if not ranked:
        stats, sdetails, sok = _search_proof(problem, settings, outcomes, ranked, pr, skipped, np.inf, t_start)
        if failures:
            return Result(problem.name, "semiclosure", "failed", Objective(name, sense, None), (),
                          Check("none", None, False, {"reason": "the NLP failed on every sign-feasible quadruple",
                                                      "search": sdetails}),
                          info, SemiclosureExtras(counts), search=stats)
        every = [o.quad.edges for o in outcomes] + list(skipped)
        proven, margin = prove_infeasible(poly, G, every, spec.margin)
        check = Check("closure-sign-test-lp", None, proven and sok,
                      {"proof": "no flat grip (G projects onto too few edges), the normals of every other "
                                "quadruple lie in a half-plane (F0 = inf) or the closure sign-test LP over its "
                                "fraction box (paper 000 §3.4) is infeasible in both orientations",
                       "quadruples_tested": len(every), "best_margin": margin, "search": sdetails})
        return Result(problem.name, "semiclosure", "infeasible", Objective(name, sense, None), (), check, info,
                      SemiclosureExtras(counts, ranking=()), search=stats)

    best = ranked[0]
    grip, quad = best.grip, best.quad
    torques = quad.torques(grip.at)
    game = primal.game(quad.directions, torques, objective)
    details: dict = {"nlp": grip.value, "primal_game": game.value, "primal_lps": game.lps}
    agrees = agree(grip.value, game.value)  # forces: the reference is its own scale

    # certificate: the best quadruple, and the runners-up shown in the ranking
    ranking = []
    for rank, o in enumerate(ranked[: max(settings.top, 1)], start=1):
        cert = _certify(o, objective)
        row = RankedQuadruple(rank, tuple(o.quad.edges), o.grip.value, o.grip.orientation,
                              tuple(float(a) for a in o.grip.at), None if cert is None else cert.upper,
                              o.grip.source, o.grip.raw_status)
        ranking.append(row)
        if cert is not None and below(cert.upper, best.grip.value):
            agrees = False  # some quadruple does better than the reported optimum
        if rank == 1:
            details.update({"certificate": cert.upper, "certificate_lower": cert.lower,
                            "certificate_steps": cert.steps, "certificate_status": cert.status})
            agrees = agrees and cert.status == "converged" and agree(grip.value, cert.upper)
    stats, sdetails, sok = _search_proof(problem, settings, outcomes, ranked, pr, skipped, grip.value, t_start)
    details["search"] = sdetails
    agrees = agrees and sok
    method = "certificate+primal-game" + ("+search-certificates" if spec.edges is None else "")
    if poly.n == 3 and objective == "total":
        cf = closed_form.triangle_total(poly.vertices)
        details["closed_form"] = cf
        method = "closed-form+" + method
        if spec.edges is None and closed_form.is_optimum(poly.vertices, G, spec.margin):
            details["closed_form_role"] = "optimum (G projects onto every side's admissible part)"
            agrees = agrees and agree(grip.value, cf)
        else:  # a fixed assignment, or G not projecting onto every side: the w = 0 bound only
            details["closed_form_role"] = "lower bound (fixed assignment, or G does not project onto every side)"
            agrees = agrees and not below(grip.value, cf, RTOL)
    fingers = tuple(
        Finger(edge=e, vertex=None, at=float(a), point=tuple(float(c) for c in poly.point(e, a)),
               direction=tuple(float(c) for c in d), torque=float(t),
               force=None if game.forces is None else float(f))
        for e, a, d, t, f in zip(quad.edges, grip.at, quad.directions, torques,
                                 game.forces if game.forces is not None else [None] * 4))
    extra = SemiclosureExtras(counts, SemiclosureGrip(tuple(quad.edges), grip.orientation, grip.source,
                                                      tuple(float(c) for c in game.direction)),
                              tuple(ranking[: settings.top]), time.perf_counter() - t_start)
    return Result(problem.name, "semiclosure", "optimal", Objective(name, sense, grip.value), fingers,
                  Check(method, details.get("certificate"), bool(agrees), details), info, extra, search=stats)
