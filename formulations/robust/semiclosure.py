"""``objective: robust`` on ``semiclosure`` (docs/theory.md §5): the grip whose worst total force F over the box
``±δ`` around every finger is smallest.

By the corner theorem the box's worst F is the larger of its two co-rotational corners' F, so the robust
optimum is ``min_x max(F(x − h), F(x + h))`` (``h = δ/L`` per finger, in fractions).  For fixed edges and one
closure orientation ``s`` each corner's face normals and determinants are affine in the centre ``x``, and
"both corners have F ≤ t" is eight second-order cones ``‖(n_m)_xy(x ± h)‖ ≤ t·s·D_m(x ± h)`` — convex in
``x``.  Hence the certificate: bisection on ``t`` over that SOCP (``largest_slack`` of the contact-region
certificate at level ``1/t``, the normals' torque rows dropped), per orientation; each attained level's
witness is scored by its exact worst case (the two corners, docs/theory.md §3's zero-torque slice), so the upper
end is attained and the lower end proven.  The assignments are ranked on the shared search driver (lower
bounds: the flat value F0 of the edges' normals, below every grip's F).  The winner is solved as the
epigraph NLP over both corners (:func:`.nlp.build_semiclosure`, Ipopt) from the certificate's grip and
cross-checked by the primal game (an LP over force directions, :mod:`..semiclosure.primal`) at both
corners of its box.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from optigrip.formulations.agreement import RTOL, agree
from optigrip.formulations.backend import Instance
from optigrip.formulations.backend import solve as solve_nlp
from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.contact_regions.certificate import largest_slack
from optigrip.formulations.contact_regions.faces import AffineFaces, affine_faces
from optigrip.formulations.friction.geometry import Grip, contact, make_grip
from optigrip.formulations.robust import corners, nlp
from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.models.closure import multisets
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo

#: The valid lower bound of any total force against a unit push (``Σx ≥ |Σ x d| = 1``).
F_LOWER = 1.0
#: A level's SOCP slack below ``-R_TOL`` refutes it (rows are O(1): unit force parts, ``|λτ| ≤ 1``).
R_TOL = 1e-9
#: Relative bracket width at which the bisection stops.
BISECT_RTOL = 1e-7


@dataclass(frozen=True)
class RobustF:
    """``lower ≤ min_x max_box F ≤ upper`` for fixed edges; ``centre`` (fractions) attains ``upper`` in
    ``orientation``; ``status`` of the bisection (``converged`` / ``stalled`` / ``infeasible``)."""

    lower: float | None
    upper: float | None
    centre: np.ndarray | None
    orientation: int | None
    steps: int
    status: str


def force_faces(grip: Grip) -> AffineFaces:
    """The grip's affine face maps with the normals' torque rows dropped: ``‖n‖`` becomes ``‖(n_m)_xy‖``."""
    f = affine_faces(grip)
    keep = np.array([1.0, 1.0, 0.0])
    return AffineFaces(f.N0 * keep, f.N1 * keep[None, :, None], f.D0, f.D1)


def half_widths(poly, edges, delta: float) -> np.ndarray:
    """Each finger's half-width ``δ/L`` in fractions of its edge."""
    return np.array([delta / poly.edge_length(e) for e in edges])


def worst_f(grip: Grip, x, h) -> float:
    """The exact worst F of the box ``x ± h`` (the two corners; ``inf``: a corner is out of closure)."""
    x = np.asarray(x, float)
    return corners.worst_case(corners.Box(grip, x - h, x + h, "total")).value


def robust_f(grip: Grip, h, max_steps: int = 120) -> RobustF:
    """The certified robust optimum of four frictionless fingers on fixed edges (module docstring)."""
    faces = force_faces(grip)
    lo, hi = grip.lo + h, grip.hi - h
    if np.any(lo > hi):
        return RobustF(None, None, None, None, 0, "infeasible")
    best, steps, lowers, stalled = None, 0, [], False
    for s in (1, -1):
        first = largest_slack(faces, s, 0.0, lo, hi, (-h, h))
        steps += 1
        if first is None or first[1] <= 1e-9:  # neither corner pair closes in this orientation
            if first is None:
                stalled = True
            continue

        def probe(t: float, s=s) -> Probe:
            out = largest_slack(faces, s, 1.0 / t, lo, hi, (-h, h))
            if out is None:
                return Probe(False, stop=True)
            x, r = out
            value = worst_f(grip, x, h)
            finite = value if np.isfinite(value) else None
            if r >= -R_TOL and not value <= t * (1 + 1e-6):
                return Probe(False, finite, x, stop=True)  # slack says attained, the grip does not: no proof
            return Probe(r >= -R_TOL and value <= t * (1 + 1e-9), finite, x)

        br = bisect(probe, F_LOWER, np.inf, sense="min", rtol=BISECT_RTOL, max_steps=max_steps)
        steps += br.steps
        stalled = stalled or br.status != "converged"
        lowers.append(br.lower)
        if br.witness is not None and (best is None or br.upper < best.upper):
            best = RobustF(None, br.upper, np.asarray(br.witness), s, 0, "")
    if best is None:
        return RobustF(None, None, None, None, steps, "stalled" if stalled else "infeasible")
    return RobustF(min(lowers), best.upper, best.centre, best.orientation, steps,
                   "stalled" if stalled else "converged")


def grip_of(poly, center, edges, torque_weight: float, margin: float) -> Grip:
    return make_grip([contact(poly, e, margin) for e in edges], 0.0, torque_weight, center)


def assignments(poly, decl, delta: float) -> list[tuple[int, ...]]:
    """The given edges, else every 4-multiset with ≥ 3 distinct edges; each edge long enough for ``±δ``."""
    if decl.edges is not None:
        found = [tuple(int(e) for e in decl.edges)]
    else:
        room = [e for e in range(poly.n) if poly.fraction_interval(e, decl.margin) is not None]
        found = [tuple(room[i] for i in c) for c in multisets(len(room), 4, 3)]
    return [e for e in found if all(poly.edge_length(x) > 2 * (decl.margin + delta) for x in e)]


def flat_bounds(poly, edge_sets) -> np.ndarray:
    """F0 per assignment (docs/theory.md §3: no grip with those normals does better), the search's lower bounds."""
    from optigrip.formulations.semiclosure.bounds import f0

    if not edge_sets:
        return np.zeros(0)
    d = np.array([[poly.inward_normal(e) for e in es] for es in edge_sets], float)
    return np.asarray(f0(d, "total")[0], float)


def _nlp(grip: Grip, h, start, orientation: int, settings):
    """The epigraph NLP of both corners from ``start``; ``(solution, centre)`` or ``(None, None)``."""
    lbx, ubx = grip.lo + h, grip.hi - h
    x0 = np.clip(start, lbx, ubx)
    t0 = worst_f(grip, x0, h)
    p = np.r_[np.column_stack([grip.D, grip.Z0, grip.Z1]).reshape(-1), h, orientation]
    sol = solve_nlp(nlp.build_semiclosure(), Instance(p, np.r_[x0, 1.001 * t0 if np.isfinite(t0) else 10.0],
                                                      np.r_[lbx, F_LOWER], np.r_[ubx, np.inf]),
                    settings.solver, settings.options)
    return (sol, np.clip(sol.x[:4], lbx, ubx)) if sol.ok else (sol, None)


def primal_worst(grip: Grip, x, h) -> float:
    """The worst F of the box by the primal game (HiGHS LPs over force directions) at both corners."""
    from optigrip.formulations.semiclosure.primal import game

    box = corners.Box(grip, np.asarray(x) - h, np.asarray(x) + h, "total")
    return max(float(game(W[:, :2], W[:, 2], "total").value) for W in corners.wrenches(box, [box.lo, box.hi]))


def nominal(problem, settings, name: str) -> Result:
    """δ = 0: the box is the grip itself and the robust objective is the nominal one, solved by the
    semiclosure family (which also prices the flat grips this module's strict-closure cones exclude)."""
    from optigrip.formulations.semiclosure.solver import solve as solve_semiclosure

    spec = problem.spec.model_copy(update={"objective": "total"})
    r = solve_semiclosure(replace(problem, spec=spec), settings)
    return replace(r, objective=replace(r.objective, name=name))


def solve(problem, settings, decl, delta: float) -> Result:
    """Solve ``objective: robust`` on a semiclosure problem (dispatched from :mod:`.solver`)."""
    t0 = time.perf_counter()
    poly, G = problem.polygon, problem.center
    name, sense = objective_for(problem.kind, "robust")
    if delta <= 0.0:
        return nominal(problem, settings, name)
    edge_sets = assignments(poly, decl, delta)

    def certify(edges):
        grip = grip_of(poly, G, edges, decl.torque_weight, decl.margin)
        return grip, robust_f(grip, half_widths(poly, edges, delta))

    def solve_picks(picks):
        out = []
        for pk in picks:
            edges = edge_sets[int(pk.item)]
            grip, rf = certify(edges)
            status = "proved" if rf.status == "infeasible" else ("failed" if rf.upper is None else "solved")
            out.append(Solved(rf.upper, status=status, payload=(edges, grip, rf)))
        return out

    ctx = SearchContext.from_settings(settings, label="robust semiclosure grips")
    out = best_first([Block(np.arange(len(edge_sets)), flat_bounds(poly, edge_sets))], solve_picks, ctx,
                     sense="min")
    stats = SearchStats(out.stats.candidates, out.stats.pruned, out.stats.solved, out.stats.failed,
                        time.perf_counter() - t0, out.stats.gap, out.stats.exhaustive)
    if not out.top:
        check = Check("robust semiclosure SOCP certificate", None, out.stats.failed == 0,
                      {"reason": f"no edge assignment keeps semiclosure with every finger anywhere within ±{delta:.6g}"})
        return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check,
                      SolverInfo(settings.solver, "not solved", 0, 0.0, 0), search=stats)
    edges, grip, rf = out.top[0][1].payload
    h = half_widths(poly, edges, delta)
    # the certificate covers both orientations globally; the NLP refines in the winner's (in the other
    # no grip beats the certificate's bracket, and Ipopt would spend its iterations proving infeasibility)
    best, xs = _nlp(grip, h, rf.centre, rf.orientation, settings)
    x = xs if xs is not None and worst_f(grip, xs, h) <= worst_f(grip, rf.centre, h) else rf.centre
    exact = corners.worst_case(corners.Box(grip, x - h, x + h, "total"))
    primal = primal_worst(grip, x, h)
    nlp_value = float(best.x[-1]) if best is not None and best.ok else None
    agrees = bool(rf.status == "converged" and nlp_value is not None and agree(nlp_value, exact.value, RTOL)
                  and agree(primal, exact.value, RTOL) and exact.value >= rf.lower * (1 - RTOL)
                  and exact.value <= rf.upper * (1 + RTOL))
    details = {"lower": rf.lower, "upper": rf.upper, "worst_corner": exact.side, "worst_case_exact": exact.value,
               "worst_case_primal_lp": primal, "nlp": nlp_value, "tolerance": delta, "orientation": rf.orientation,
               "proof": "corner theorem: the box's worst F is at its two co-rotational corners; the bracket is the "
                        "bisection on t over the SOCP of both corners' cones ‖(n_m)_xy‖ ≤ t·s·D_m, per orientation"}
    fingers = []
    for e, a in zip(edges, x):
        pt, d = poly.point(e, a), poly.inward_normal(e)
        tau = float((pt - G)[0] * d[1] - (pt - G)[1] * d[0])
        fingers.append(Finger(int(e), None, float(a), tuple(pt), tuple(d), tau, None))
    info = SolverInfo(settings.solver, best.raw_status if best is not None else "failed",
                      best.iterations if best is not None else 0, best.seconds if best is not None else 0.0, 2)
    check = Check("robust semiclosure SOCP certificate + primal game at both corners", rf.lower, agrees, details)
    return Result(problem.name, problem.kind, "optimal", Objective(name, sense, exact.value, bound=rf.lower),
                  tuple(fingers), check, info, search=stats)
