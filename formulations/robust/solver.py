"""``objective: robust`` (docs/theory.md §5): the grip whose worst ε over the box ``±δ`` around every free finger is
largest, for any kind whose family declares ``placement`` (force-closure, fourth-finger, friction-grasp),
with four primitive wrenches (four frictionless fingers, or two with friction); semiclosure's robust
optimum (smallest worst F) is :mod:`.semiclosure`'s.

Per edge assignment the certificate (:func:`.optimum.robust_optimum`: bisection on the level over the
contact-region SOCP with regions of length 2δ) brackets the robust optimum globally; the assignments are
ranked on the shared search driver.  The winner is solved as the robust epigraph NLP (:mod:`.nlp`, Ipopt)
from the certificate's grip, and cross-checked: the NLP's value inside the certificate's bracket, and the
exact worst case of its box (the two corners, candidate normals and qhull) equal to it.
"""
from __future__ import annotations

import time
from itertools import combinations

import numpy as np

from optigrip.formulations.agreement import BRACKET_RTOL, EPSILON_UNIT, RTOL, agree, within
from optigrip.formulations.backend import Instance
from optigrip.formulations.backend import solve as solve_nlp
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.formulations.friction.geometry import contact, make_grip
from optigrip.formulations.robust import corners, nlp
from optigrip.formulations.robust.attach import placement
from optigrip.formulations.robust.model import resolve_tolerance
from optigrip.formulations.robust.optimum import robust_optimum
from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.models.closure import multisets
from optigrip.models.errors import InputError
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo


def _declaration(problem):
    decl = placement(problem)
    if decl is None:
        raise InputError("objective: robust needs a polygon (the raw wrench form has no lengths)", key="objective")
    if getattr(problem.spec, "max_width", None) is not None:
        raise InputError("objective: robust does not model a jaw's opening limit yet; drop max_width or use the "
                         "nominal objective", key="max_width")
    if decl.quality == "total" and decl.friction == 0 and decl.contacts == 4:
        return decl  # semiclosure: :mod:`.semiclosure`
    if decl.quality == "l1" and decl.friction > 0 and decl.contacts in (3, 4):
        if decl.edges is None or (decl.fixed is not None and any(f is not None for f in decl.fixed)):
            raise InputError(f"objective: robust with {decl.contacts} frictional contacts is bracketed by a branch "
                             f"and bound for fixed edges only: give every contact's edge in fingers (no at)",
                             key="fingers")
        return decl  # more than four wrenches: :mod:`.many`
    four = decl.quality == "l1" and ((decl.friction == 0 and decl.contacts == 4) or
                                     (decl.friction > 0 and decl.contacts == 2))
    if not four:
        raise InputError(f"objective: robust is certified for four primitive wrenches (4 frictionless fingers, or "
                         f"2 contacts with friction, quality l1); this problem has {decl.contacts} contacts with "
                         f"friction {decl.friction} and quality {decl.quality}", key="objective")
    return decl


def assignments(problem, decl) -> list[tuple[int, ...]]:
    """The given edges, else every pair (two frictional contacts) or 4-multiset with ≥ 3 distinct edges."""
    if decl.edges is not None:
        return [tuple(decl.edges)]
    poly = problem.polygon
    room = [e for e in range(poly.n) if poly.fraction_interval(e, decl.margin) is not None]
    if decl.contacts == 2:
        return [tuple(c) for c in combinations(room, 2)]
    return [tuple(room[i] for i in c) for c in multisets(len(room), 4, 3)]


def solve(problem, settings) -> Result:
    """Solve ``objective: robust`` for the problem's kind (the pipeline dispatches here)."""
    t0 = time.perf_counter()
    decl = _declaration(problem)
    poly, G = problem.polygon, problem.center
    delta = resolve_tolerance(decl.tolerance, poly.radius_about(G))
    if decl.quality == "total":
        from optigrip.formulations.robust import semiclosure

        return semiclosure.solve(problem, settings, decl, delta)
    if decl.friction > 0 and decl.contacts > 2:
        from optigrip.formulations.robust import many

        return many.solve(problem, settings, decl, delta)
    name, sense = objective_for(problem.kind, "robust")
    edges_list = [e for e in assignments(problem, decl)
                  if all(poly.edge_length(x) > 2 * (decl.margin + delta) for x in e)]
    fixed = decl.fixed if decl.fixed is not None else (None,) * decl.contacts

    def certify(edges):
        return robust_optimum(poly, G, edges, decl.friction, decl.torque_weight, delta, decl.margin, fixed=fixed)

    def solve_picks(picks):
        out = []
        for p in picks:
            ro = certify(edges_list[int(p.item)])
            out.append(Solved(None, status="proved", payload=(edges_list[int(p.item)], ro)) if ro.lower is None
                       else Solved(ro.lower, payload=(edges_list[int(p.item)], ro)))
        return out

    ctx = SearchContext.from_settings(settings, label="robust grips")
    bounds = np.full(len(edges_list), np.inf)
    out = best_first([Block(np.arange(len(edges_list)), bounds)], solve_picks, ctx, sense="max")
    stats = SearchStats(out.stats.candidates, out.stats.pruned, out.stats.solved, out.stats.failed,
                        time.perf_counter() - t0, out.stats.gap, out.stats.exhaustive)
    info0 = SolverInfo(settings.solver, "not solved", 0, 0.0, 0)
    if not out.top:
        check = Check("robust SOCP certificate", None, out.stats.failed == 0,
                      {"reason": f"no edge assignment closes with every free finger anywhere within ±{delta:.6g}"})
        return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check, info0,
                      search=stats)
    _, top = out.top[0]
    edges, ro = top.payload
    k = len(edges)
    grip = make_grip([contact(poly, e, decl.margin, at) for e, at in zip(edges, fixed)], decl.friction,
                     decl.torque_weight, G)
    L = np.array([poly.edge_length(e) for e in edges])
    h = np.array([0.0 if f is not None else delta / Lc for f, Lc in zip(fixed, L)])
    lbx, ubx = grip.lo + h, grip.hi - h
    best_nlp, best_x = None, None
    x_start = np.clip(ro.centre, lbx, ubx)
    t_start = 0.999 * corners.worst_case(corners.Box(grip, x_start - h, x_start + h, "l1")).value  # feasible
    for s in (1, -1):  # the certificate's grip closes in one orientation; the NLP tries both
        p = np.r_[np.column_stack([grip.D, grip.Z0, grip.Z1]).reshape(-1), h, s]
        sol = solve_nlp(nlp.build(k), Instance(p, np.r_[x_start, t_start], np.r_[lbx, -np.inf],
                                               np.r_[ubx, np.inf]), settings.solver, settings.options)
        if sol.ok and (best_nlp is None or sol.x[-1] > best_nlp.x[-1]):
            best_nlp, best_x = sol, np.clip(sol.x[:k], lbx, ubx)
    x = best_x if best_nlp is not None else ro.centre
    box = corners.Box(grip, x - h, x + h, "l1")
    exact = corners.worst_case(box)
    qh = min(max(0.0, epsilon_qhull(corners.wrenches(box, c))) for c in (box.lo, box.hi))
    nlp_value = float(best_nlp.x[-1]) if best_nlp is not None else None
    value = exact.value  # what the grip attains: the exact worst case of its box
    agrees = bool(best_nlp is not None and agree(nlp_value, exact.value, BRACKET_RTOL, EPSILON_UNIT)
                  and agree(qh, exact.value, BRACKET_RTOL, EPSILON_UNIT)
                  and within(exact.value, ro.lower, ro.upper, RTOL, EPSILON_UNIT)
                  and exact.value <= ro.nominal * (1 + RTOL))
    details = {"lower": ro.lower, "upper": ro.upper, "nominal_optimum": ro.nominal, "worst_corner": exact.side,
               "worst_case_exact": exact.value, "worst_case_qhull": qh, "nlp": nlp_value, "tolerance": delta,
               "proof": "corner theorem: the box's worst ε is at its two co-rotational corners; the bracket is the "
                        "bisection over the contact-region SOCP (regions of length 2δ), per closure orientation"}
    fingers = []
    for e, a in zip(edges, x):
        pt, d = poly.point(e, a), poly.inward_normal(e)
        tau = float((pt - G)[0] * d[1] - (pt - G)[1] * d[0])
        fingers.append(Finger(int(e), None, float(a), tuple(pt), tuple(d), tau, None))
    sol = best_nlp
    info = (SolverInfo(settings.solver, sol.raw_status, sol.iterations, sol.seconds, 2) if sol is not None
            else SolverInfo(settings.solver, "failed", 0, 0.0, 2))
    check = Check("robust SOCP certificate + corners (candidate normals, qhull)", ro.upper, agrees, details)
    return Result(problem.name, problem.kind, "optimal" if sol is not None else "failed",
                  Objective(name, sense, value, bound=ro.upper), tuple(fingers), check, info, search=stats)


def nlps(problem):
    """The robust epigraph NLP's structure and one instance (what ``optigrip compile`` shows for
    ``objective: robust``): the two-corner NLP of the first edge assignment, started at its centre
    interval's middle; none for more than four wrenches (a branch and bound, no NLP)."""
    decl = _declaration(problem)
    poly, G = problem.polygon, problem.center
    delta = resolve_tolerance(decl.tolerance, poly.radius_about(G))
    if decl.friction > 0 and decl.contacts > 2:
        return []
    if decl.quality == "total":
        from optigrip.formulations.robust import semiclosure

        edges = (semiclosure.assignments(poly, decl, delta) or [None])[0]
        structure, fixed = nlp.build_semiclosure(), (None,) * 4
    else:
        edges = ([e for e in assignments(problem, decl) if all(poly.edge_length(x) > 2 * (decl.margin + delta)
                                                                for x in e)] or [None])[0]
        structure, fixed = nlp.build(decl.contacts), decl.fixed or (None,) * decl.contacts
    if edges is None:
        return []
    grip = make_grip([contact(poly, e, decl.margin, at) for e, at in zip(edges, fixed)], decl.friction,
                     decl.torque_weight, G)
    h = np.array([0.0 if f is not None else delta / poly.edge_length(e) for e, f in zip(edges, fixed)])
    lbx, ubx = grip.lo + h, np.maximum(grip.hi - h, grip.lo + h)
    p = np.r_[np.column_stack([grip.D, grip.Z0, grip.Z1]).reshape(-1), h, 1.0]
    return [(structure, Instance(p, np.r_[0.5 * (lbx + ubx), 1.0], np.r_[lbx, -np.inf], np.r_[ubx, np.inf]))]
