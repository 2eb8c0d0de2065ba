"""Force closure and fourth-finger placement (docs/theory.md §3, §3.1; paper 001): four frictionless fingers on
edges, any subset free, maximising the Ferrari–Canny L1 ε through one compiled epigraph NLP.

Pipeline: fingers → closure sign test per orientation (LP witness = start) → NLP → cross-checks:
Proposition 3 for one free finger, the bisection certificate for two or more, qhull always.
With no ``fingers`` the search is best-first over rigorous bounds (:func:`.search.search_bounded`,
:mod:`.bounds`), its pruning audited by the exhaustive route; ``Settings.exhaustive`` solves every
multiset instead.  Either way ``Result.search`` and ``check.details["search"]`` carry the counts.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from optigrip.formulations.agreement import RTOL, above, agree, within
from optigrip.formulations.backend import Instance
from optigrip.formulations.edges import EdgeArrays
from optigrip.formulations.epigraph import SymbolicNLP
from optigrip.formulations.force_closure import grip, search
from optigrip.formulations.force_closure.certificate import certify
from optigrip.formulations.force_closure.extras import (
    FixedFlag,
    ForceClosureExtras,
    FreeFinger,
    RankedAssignment,
    TorqueWeight,
)
from optigrip.formulations.force_closure.nlp import epsilon_nlp
from optigrip.formulations.force_closure.proposition3 import enumerate_case
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.formulations.search import SearchContext
from optigrip.models.closure import directions_can_close, multisets
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo
from optigrip.models.spec import Problem


def _prop3(fingers: grip.Fingers):
    """Proposition 3 for the single free finger, fixed fingers in the user's order."""
    (free,) = fingers.free
    fixed = [k for k in range(4) if k != free]
    ang = fingers.angles
    tau = fingers.torques([fingers.lines[k].lo for k in range(4)])
    return enumerate_case(ang[fixed], tau[fixed], ang[free], fingers.torque_range(free), fingers.torque_weight,
                          names=tuple(k + 1 for k in fixed) + (free + 1,))


def plausible(value: float | None, kappa: float) -> bool:
    """An ε the physics allows: finite and in ``(0, κ]`` (up to the agreement band), or None."""
    return value is None or (bool(np.isfinite(value)) and 0.0 < value and not above(value, kappa))


def cross_check(fingers: grip.Fingers, a: search.Assignment) -> tuple[Check, FreeFinger | None]:
    """Independent checks of an assignment's answer; returns the Check and, for one free finger, its
    Proposition 3 record (plots and reports draw it)."""
    value = a.value
    kappa = fingers.epsilon_scale  # ε ≤ κ: every tolerance below is relative to it
    qh = epsilon_qhull(fingers.wrenches(a.at)) if a.at is not None else None
    details = {"qhull": qh, "epsilon_scale": kappa}
    extra = None
    free = fingers.free
    if len(free) == 1:
        e = _prop3(fingers)
        ref = e.Q if e.feasible and e.Q > 0.0 else None
        details.update(e.details())
        details["candidates"] = [{"equation": q, "tau": t, "Q": v, "accepted": ok} for q, t, v, ok in e.candidates]
        extra = FreeFinger(free[0], tuple(e.R_4), None if e.R_fc is None else tuple(e.R_fc), e.tau_opt)
        method = "proposition3+qhull"
    elif len(free) >= 2:
        c = certify(fingers.lines, fingers.torque_weight)
        ref = c.lower
        details.update(c.details())
        method = "bisection-certificate+qhull"
        if ref is not None and value is not None and not within(value, c.lower, c.upper, RTOL, kappa):
            ref = c.upper  # outside the bracket: make the disagreement visible below
    else:
        ref = qh if qh is not None and qh > 0.0 else None
        method = "qhull"
    agrees = agree(value, ref, RTOL, kappa) and (value is None or agree(value, qh, RTOL, kappa))
    if a.status == "failed" or not plausible(value, kappa):
        agrees = False
    return Check(method, ref, agrees, details), extra


def _fingers_out(fingers: grip.Fingers, at) -> tuple[Finger, ...]:
    at = np.clip(np.asarray(at, dtype=float), *fingers.box())  # the NLP may relax bounds by ~1e-8
    w = fingers.wrenches(at)
    beta = grip.equilibrium_forces(w)
    tau = fingers.torques(at)
    angles = fingers.angles
    out = []
    for k, ln in enumerate(fingers.lines):
        extras = FixedFlag(bool(fingers.fixed[k]))
        if fingers.raw:
            out.append(Finger(None, None, None, None, None, float(tau[k]), float(beta[k]),
                              angle=float(angles[k]), extras=extras))
        else:
            edge = fingers.edges[k]
            out.append(Finger(edge, None, float(at[k]), None, tuple(float(x) for x in ln.direction),
                              float(tau[k]), float(beta[k]), extras=extras))
    return tuple(out)


def _with_points(problem: Problem, fingers: tuple[Finger, ...]) -> tuple[Finger, ...]:
    if problem.polygon is None:
        return fingers
    return tuple(replace(f, point=tuple(float(x) for x in problem.polygon.point(f.edge, f.at))) for f in fingers)


def _result(problem: Problem, a: search.Assignment, check: Check, info: SolverInfo,
            extras: ForceClosureExtras) -> Result:
    name, sense = objective_for(problem.kind)
    if a.status == "optimal" and not plausible(a.value, a.fingers.epsilon_scale):
        a = replace(a, status="failed")  # non-finite or absurd ε is never reported optimal
        extras = replace(extras, reason="the NLP's ε is outside (0, κ]: not a force-closure optimum")
    if a.status == "optimal":
        fingers = _with_points(problem, _fingers_out(a.fingers, a.at))
        extras = replace(extras, orientation=a.orientation,
                         wrenches=tuple(tuple(map(float, w)) for w in a.fingers.wrenches(a.at)))
    else:
        fingers = ()
    return Result(name=problem.name, problem=problem.kind, status=a.status,
                  objective=Objective(name, sense, a.value if a.status == "optimal" else None),
                  fingers=fingers, check=check, solver=info, extras=extras)


def _lambda_report(problem: Problem) -> TorqueWeight:
    """The λ used and its units (docs/theory.md §1), for the result."""
    poly = None if problem.raw_form else problem.polygon
    return TorqueWeight.of(problem.spec.torque_weight, poly, problem.center, grip.torque_weight(problem))


def _info(settings, chosen, solves) -> SolverInfo:
    raw = chosen.raw_status if chosen is not None else ("not solved: no closure" if not solves else
                                                        solves[0].raw_status)
    return SolverInfo(settings.solver, raw, sum(s.iterations for s in solves), sum(s.seconds for s in solves),
                      len(solves))


def _certify_unsolved(out: search.SearchOutcome, best: search.Assignment, check: Check) -> Check:
    """Assignments whose NLP failed (in any orientation) are bounded by the certificate instead: one
    that certifiably beats the reported best makes the search's answer wrong, and says so."""
    unsure = [a for a in out.ranked if a is not best and any(not s.ok for s in a.solves)]
    if not unsure:
        return check
    rows, beaten = [], False
    for a in unsure:
        c = certify(a.fingers.lines, a.fingers.torque_weight)
        rows.append({"edges": list(a.fingers.edges), "nlp": a.value, "certified_lower": c.lower,
                     "certified_upper": c.upper})
        beaten |= c.lower is not None and above(c.lower, best.value, RTOL, a.fingers.epsilon_scale)
    return replace(check, agrees=check.agrees and not beaten,
                   details={**check.details, "failed_nlp_certified": rows})


def _audit_pruned(problem: Problem, out, settings, check: Check, summary: dict) -> Check:
    """An independent look at the bound's proof: the best-bounded multisets the search pruned are solved
    by the exhaustive route (sign-test LP witness start, one NLP per orientation, no bound code) and
    valued by qhull; one above the K-th best value found means the pruning was wrong, and the check
    says so (``agrees: false``)."""
    top = getattr(out, "pruned_top", ())
    if not top:
        return replace(check, details={**check.details, "search": summary})
    spec, top_k = problem.spec, max(settings.top, 1)
    values = sorted((a.value for a in out.ranked if a.status == "optimal"), reverse=True)
    kth = values[top_k - 1] if len(values) >= top_k else 0.0  # the incumbent that pruned them
    worst = 0.0
    for edges, _bound in top:
        fingers = grip.on_edges(problem.polygon, problem.center, edges, spec.margin, grip.torque_weight(problem))
        a = search.solve_assignment(fingers, settings.solver, settings.options)
        val = epsilon_qhull(fingers.wrenches(a.at)) if a.status == "optimal" else 0.0
        worst = max(worst, val)
    ok = not above(worst, kth)  # relative: ε scales with λ and the part
    audit = {"pruned_resolved": len(top), "best_value": worst, "kth_best": kth, "ok": ok}
    return replace(check, agrees=check.agrees and ok,
                   details={**check.details, "search": {**summary, "audit": audit}})


#: The progress label of the bounded search: its candidates are (multiset, orientation) pairs, not the
#: multisets that ``search.candidates`` counts.
SEARCH_LABEL = "force-closure pairs"


def _run_search(problem: Problem, settings) -> tuple[search.SearchOutcome, dict, SearchStats]:
    """The pruned best-first search, or every candidate with ``settings.exhaustive``; counts for ``check``."""
    spec = problem.spec
    t0 = time.perf_counter()
    if settings.exhaustive:
        out = search.search_edges(problem.polygon, problem.center, spec.margin, grip.torque_weight(problem),
                                  settings.solver, settings.options, settings.progress)
        seconds = time.perf_counter() - t0
        failed = tuple("+".join(map(str, a.fingers.edges)) for a in out.ranked if a.status == "failed")
        summary = {"candidates": out.candidates, "pruned_by_directions": out.pruned_directions,
                   "pruned_by_closure_lp": out.pruned_closure, "solved": len(out.ranked), "failed": out.failed,
                   "pruned_by_bound": 0, "exhaustive": True}
        stats = SearchStats(out.candidates, 0, len(out.ranked), out.failed, seconds, None, True, failed)
        return out, summary, stats
    out = search.search_bounded(problem.polygon, problem.center, spec.margin, grip.torque_weight(problem),
                                settings.solver, settings.options,
                                SearchContext.from_settings(settings, label=SEARCH_LABEL, min_total=0))
    solved = sum(1 for a in out.ranked if a.status == "optimal")
    summary = {"candidates": out.candidates, "pruned_by_bound": out.pruned_by_bound,
               "of_which_by_directions": out.pruned_directions, "no_closure_by_lp": out.certified_no_closure,
               "solved": solved, "nlp_solves": out.solved_nlps, "failed": out.failed,
               "failed_candidates": list(out.failed_candidates), "bound_gap": out.bound_gap,
               "exhaustive": False, "proof": "unsolved multisets: upper bound <= K-th best (bounds.py)"}
    stats = SearchStats(out.candidates, out.pruned_by_bound, solved, out.failed, out.seconds, out.bound_gap,
                        False, out.failed_candidates)
    return out, summary, stats


def _solve_search(problem: Problem, settings) -> Result:
    out, summary, stats = _run_search(problem, settings)
    solves = [s for a in out.ranked for s in a.solves]
    best = out.best
    ranking = tuple(RankedAssignment(r + 1, tuple(a.fingers.edges), None if a.at is None else tuple(a.at.tolist()),
                                     a.value, a.status) for r, a in enumerate(out.ranked[:max(settings.top, 1)]))
    lam = _lambda_report(problem)
    if best is None:
        a = search.Assignment(None, "infeasible", None, None, 1, None)
        check = Check("closure-lp", None, True, {"reason": "no 4-multiset of edges admits force closure",
                                                 "search": summary})
        return replace(_result(problem, a, check, _info(settings, None, solves), ForceClosureExtras(lam, ranking=())),
                       search=stats)
    if best.value is None:  # every NLP failed: a failed search, reported as such
        check = Check("none", None, False, {"reason": f"the NLP failed on all {len(out.ranked)} candidates",
                                            "search": summary})
        return replace(_result(problem, best, check, _info(settings, best.solution, solves),
                               ForceClosureExtras(lam, ranking=ranking)), search=stats)
    check, free = cross_check(best.fingers, best)
    check = _certify_unsolved(out, best, check)
    check = _audit_pruned(problem, out, settings, check, summary)
    extras = ForceClosureExtras(lam, free, edges=tuple(best.fingers.edges), ranking=ranking)
    return replace(_result(problem, best, check, _info(settings, best.solution, solves), extras), search=stats)


def solve(problem: Problem, settings) -> Result:
    """Solve a force-closure or fourth-finger problem and cross-check it (the family contract)."""
    if problem.kind == "force-closure" and problem.spec.fingers is None:
        return _solve_search(problem, settings)
    fingers = grip.from_problem(problem)
    a = search.solve_assignment(fingers, settings.solver, settings.options)
    check, free = cross_check(fingers, a)
    if free is not None and a.status == "optimal":
        free = replace(free, tau_nlp=float(fingers.torques(a.at)[fingers.free[0]]))
    return _result(problem, a, check, _info(settings, a.solution, list(a.solves)),
                   ForceClosureExtras(_lambda_report(problem), free))


def nlps(problem: Problem) -> list[tuple[SymbolicNLP, Instance]]:
    """The one compiled structure of this family and a representative instance of the problem."""
    if problem.kind == "force-closure" and problem.spec.fingers is None:
        poly, spec = problem.polygon, problem.spec
        lam = grip.torque_weight(problem)
        fingers = None
        for edges in multisets(poly.n, 4, 3):
            if directions_can_close([poly.inward_normal(e) for e in edges]):
                fingers = grip.on_edges(poly, problem.center, edges, spec.margin, lam)
                if fingers is not None and search.closure_witnesses(fingers):
                    break
        if fingers is None:
            fingers = grip.on_edges(poly, problem.center, (0, 1, 2, 2), 0.0, lam)
    else:
        fingers = grip.from_problem(problem)
    wit = search.closure_witnesses(fingers)
    s, at0 = (wit[0].orientation, wit[0].at) if wit else (1, 0.5 * np.add(*fingers.box()))
    return [(epsilon_nlp(), grip.instance(fingers, s, at0))]


def instances(problem: Problem, limit: int = 600) -> tuple[SymbolicNLP, list[Instance], np.ndarray]:
    """The NLP instances a whole-polygon search of ``problem`` would solve first: its ``limit`` best
    candidate quadruples by their certified bound, each started at the centre of its best fraction cell
    with ``t0 = ε(x0)`` — real instances of one structure, for solver benchmarks — and their edges
    (``limit`` × 4).  The NLP's first four variables are the fractions on those edges; its last is its
    epigraph variable, in the NLP's own scaling (score a solution's ε with ``references.contact_sampler``)."""
    from optigrip.formulations.force_closure import bounds

    lam = grip.torque_weight(problem)
    ed = EdgeArrays.from_polygon(problem.polygon, problem.center, problem.spec.margin, lam)
    quads, ranked, _ = bounds.candidate_quadruples(ed)
    er = ed.take(ranked)
    qb, cell = bounds.quadruple_bounds(bounds.TripleTable(er), quads)
    qi, si = np.nonzero(qb > 0)
    out, edges = [], []
    for k in np.argsort(-qb[qi, si])[:limit]:
        q, s = quads[qi[k]], (1, -1)[si[k]]
        fingers = grip.on_edges(problem.polygon, problem.center, ranked[q], problem.spec.margin, lam)
        at0 = bounds.cell_centre(er, q[None], np.array([cell[qi[k], si[k]]]), 2)[0]
        inst = grip.instance(fingers, s, at0)
        t0 = float(bounds.epsilon(er, q, at0, orientation=s))
        out.append(replace(inst, x0=np.r_[inst.x0[:4], t0 if np.isfinite(t0) else -1.0]))
        edges.append(ranked[q])
    return epsilon_nlp(), out, np.array(edges, dtype=int).reshape(-1, 4)
