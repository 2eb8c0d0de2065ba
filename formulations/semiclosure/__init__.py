"""Form semiclosure (paper 000 §3; SPEC §3.2): four frictionless fingers on edges minimising the
worst-case total (L1) or largest (L-infinity) finger force against a unit force through G.

Pipeline: sign-test LP per quadruple and orientation -> epigraph NLP (``nlp``) -> best grip mapped back
to edges, fractions, points, torques -> three independent cross-checks: the bisection certificate
(``certificate``), the primal game by LP at the returned grip (``primal``) and, for triangles, the
closed form (``closed_form``).
"""
from __future__ import annotations

import time
from itertools import combinations

import numpy as np
from optigrip.formulations.backend import Instance
from optigrip.formulations.semiclosure import certificate, closed_form, primal
from optigrip.formulations.semiclosure import nlp as formulation
from optigrip.formulations.semiclosure.search import Outcome, edge_sets, prove_infeasible, quadruple, search
from optigrip.models.closure import closure_lp
from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo, objective_for

#: Relative agreement demanded between the NLP, the certificate, the primal game and the closed form.
RTOL = 1e-5


def nlps(problem):
    """The compiled structure of the problem's objective and one representative instance (the first
    candidate quadruple, started at its closure witness when it has one)."""
    objective = problem.spec.objective
    es = edge_sets(problem.polygon, problem.spec.edges)[0]
    quad = quadruple(problem.polygon, problem.center, es, problem.spec.margin)
    test = closure_lp(quad.lines)
    lo, hi = (np.array([getattr(ln, k) for ln in quad.lines]) for k in ("lo", "hi"))
    at0 = test.witness if test.feasible else 0.5 * (lo + hi)
    tau = [np.array([ln.torque(a) for ln, a in zip(quad.lines, at)]) for at in (lo, hi, at0)]
    p = formulation.parameters(quad.directions, np.minimum(tau[0], tau[1]), np.maximum(tau[0], tau[1]),
                               test.orientation)
    inst: Instance = formulation.instance(objective, p, tau[2])
    return [(formulation.build(objective), inst)]


def _flat_values(quad, objective: str) -> list[float]:
    """The primal game (LPs) at the flat grips, three or four fingers at G's projections: the grips
    the bisection cannot see (its normalisation ``sum D = 1`` excludes flat tetrahedra)."""
    lo, hi = (np.minimum(*quad.torque_box), np.maximum(*quad.torque_box))
    out = []
    for fingers in [c for r in (3, 4) for c in combinations(range(4), r)]:
        if all(lo[k] <= 0.0 <= hi[k] for k in fingers):
            tau = np.where(np.isin(np.arange(4), fingers), 0.0, 0.5 * (lo + hi))
            out.append(primal.game(quad.directions, tau, objective).value)
    return out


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


def _close(a: float, b: float, rtol: float = RTOL) -> bool:
    return bool(np.isfinite(a) and np.isfinite(b) and abs(a - b) <= rtol * max(abs(a), abs(b)))


def _solver_info(outcomes, solver: str, best: Outcome | None) -> SolverInfo:
    sols = [s for o in outcomes for s in o.solutions]
    raw = best.grip.raw_status if best is not None and best.grip is not None else "none"
    return SolverInfo(solver, raw, sum(s.iterations for s in sols), sum(s.seconds for s in sols), len(sols))


def solve(problem, settings) -> Result:
    """Search (or solve the fixed ``edges``), cross-check and report in the user's terms."""
    spec, poly, G = problem.spec, problem.polygon, problem.center
    objective = spec.objective
    name, sense = objective_for("semiclosure", objective)
    t_start = time.perf_counter()
    found = search(poly, G, objective, settings.solver, settings.options, spec.edges, spec.margin,
                   settings.progress)
    ranked = found.ranked
    info = _solver_info(found.outcomes, settings.solver, ranked[0] if ranked else None)
    counts = {"candidates": len(found.outcomes) + len(found.skipped), "skipped_directions": len(found.skipped),
              "sign_test_feasible": sum(o.feasible for o in found.outcomes), "solved": len(ranked),
              "nlp_failures": len(found.failures)}

    if not ranked:
        if found.failures:
            return Result(problem.name, "semiclosure", "failed", Objective(name, sense, None), (),
                          Check("none", None, False, {"reason": "the NLP failed on every sign-feasible quadruple"}),
                          info, {"quadruples": counts})
        every = [o.quad.edges for o in found.outcomes] + list(found.skipped)
        proven, margin = prove_infeasible(poly, G, every, spec.margin)
        check = Check("closure-sign-test-lp", None, proven,
                      {"proof": "the closure sign-test LP over the fraction box (paper 000 §3.4) is infeasible "
                                "for every quadruple in both orientations",
                       "quadruples_tested": len(every), "best_margin": margin})
        return Result(problem.name, "semiclosure", "infeasible", Objective(name, sense, None), (), check, info,
                      {"quadruples": counts, "ranking": []})

    best = ranked[0]
    grip, quad = best.grip, best.quad
    torques = quad.torques(grip.at)
    game = primal.game(quad.directions, torques, objective)
    details: dict = {"nlp": grip.value, "primal_game": game.value, "primal_lps": game.lps}
    agrees = _close(grip.value, game.value)

    # certificate: the best quadruple, and the runners-up shown in the ranking
    ranking = []
    for rank, o in enumerate(ranked[: max(settings.top, 1)], start=1):
        cert = _certify(o, objective)
        row = {"rank": rank, "edges": list(o.quad.edges), "value": o.grip.value, "orientation": o.grip.orientation,
               "at": [float(a) for a in o.grip.at], "certificate": None if cert is None else cert.upper,
               "source": o.grip.source, "solver_status": o.grip.raw_status}
        ranking.append(row)
        if cert is not None and cert.upper < best.grip.value * (1 - RTOL):
            agrees = False  # some quadruple does better than the reported optimum
        if rank == 1:
            details.update({"certificate": cert.upper, "certificate_lower": cert.lower,
                            "certificate_steps": cert.steps, "certificate_status": cert.status})
            agrees = agrees and cert.status == "converged" and _close(grip.value, cert.upper)
    method = "certificate+primal-game"
    if poly.n == 3:
        cf = closed_form.triangle_total(poly.vertices) if objective == "total" else None
        if cf is not None:
            details["closed_form"] = cf
            method = "closed-form+" + method
            if spec.edges is None:
                agrees = agrees and _close(grip.value, cf)
            else:  # a fixed assignment: the closed form is a lower bound (the w = 0 polygon)
                details["closed_form_role"] = "lower bound for a fixed assignment"
                agrees = agrees and grip.value >= cf * (1 - RTOL)
    fingers = tuple(
        Finger(edge=e, vertex=None, at=float(a), point=tuple(float(c) for c in poly.point(e, a)),
               direction=tuple(float(c) for c in d), torque=float(t),
               force=None if game.forces is None else float(f))
        for e, a, d, t, f in zip(quad.edges, grip.at, quad.directions, torques,
                                 game.forces if game.forces is not None else [None] * 4))
    extra = {"edges": list(quad.edges), "orientation": grip.orientation, "grip_source": grip.source,
             "worst_direction": [float(c) for c in game.direction],
             "ranking": ranking[: settings.top], "quadruples": counts,
             "seconds_total": time.perf_counter() - t_start}
    return Result(problem.name, "semiclosure", "optimal", Objective(name, sense, grip.value), fingers,
                  Check(method, details.get("certificate"), bool(agrees), details), info, extra)
