"""Three-finger prehension (docs/theory.md §2, paper 000 Section 2): the optimum grip of a polygon whose weight
is carried by friction at three fingertips.

``contacts`` fixes the features (three edges or reflex vertices, or an anti-parallel pair with one edge
given twice); without it every feature triple and anti-parallel pair is searched (:mod:`search`).
Every grip is solved by the epigraph NLP (:mod:`nlp`) and checked independently (:mod:`analytic`,
:mod:`sampling`).  Results speak the user's terms: world points, edge fractions, force magnitudes for
the given W and mu, the user's finger order.

Per finger, ``vertical_load`` is the share ``w_i = W lambda_i`` of the weight it carries by friction
and ``friction_share = |w_i| / (mu F_i)`` the fraction of its friction capacity that uses (1 for the
finger that limits the grip).  Vertex fingers report ``side``: ``"ahead"`` (H - V in the vertex's
normal cone, as paper 000 requires) or ``"behind"`` (the Departure of docs/theory.md §2); ``extras.grip.far_side_used``
says whether any finger uses the far side (the records are in :mod:`.extras`).
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from optigrip.formulations.forces.beside import cone_slack
from optigrip.formulations.prehension import certify
from optigrip.formulations.prehension.bounds import anti_parallel
from optigrip.formulations.prehension.extras import FingerLoad, GripSummary, PrehensionExtras, RankedGrip
from optigrip.formulations.prehension.geometry import all_features, canonical, edge_feature, frame_for, vertex_feature
from optigrip.formulations.prehension.grips import Candidate, pair_instance, pair_start, structure, triple_instance
from optigrip.formulations.prehension.options import nlp_options
from optigrip.formulations.prehension.sampling import seeds
from optigrip.formulations.prehension.search import Ctx, Solved, candidates, search, solve_candidate
from optigrip.formulations.search import SearchContext
from optigrip.models.errors import InputError
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo

__all__ = ["solve", "nlps"]


def _from_contacts(problem, frame) -> Candidate:
    poly, spec = problem.polygon, problem.spec
    feats = [edge_feature(poly, c.edge, frame, spec.margin) if c.edge is not None
             else vertex_feature(poly, c.vertex, frame) for c in spec.contacts]
    edges = [c.edge for c in spec.contacts]
    repeated = [e for e in set(edges) if e is not None and edges.count(e) == 2]
    if repeated:
        e2 = repeated[0]
        single = next(k for k, e in enumerate(edges) if e != e2)
        twice = [k for k, e in enumerate(edges) if e == e2]
        return Candidate("pair", (feats[single], feats[twice[0]]), (single, *twice))
    ordered, order = canonical(feats)
    return Candidate("triple", ordered, order)


def _ctx(problem, settings) -> Ctx:
    spec = problem.spec
    return Ctx(spec.objective, spec.weight, spec.friction, settings.solver,
               nlp_options(settings.solver, settings.options))


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _fingers(s: Solved, ctx: Ctx, frame, center) -> tuple[Finger, ...]:
    g = s.grip
    total, _ = g.forces(ctx.weight, ctx.mu)
    out = [None] * 3
    for k, f in enumerate(s.candidate.finger_features):
        point = frame.to_world(g.points[k])
        d = g.directions[k]
        force = total * float(g.sigma[k])
        load = ctx.weight * float(g.lam[k])
        extras = FingerLoad(load, abs(load) / (ctx.mu * force) if force > 0 else None,
                            ("ahead" if g.sides[k] > 0 else "behind") if f.kind == "V" else None,
                            cone_slack(ctx.mu, force, load))
        out[s.candidate.order[k]] = Finger(edge=f.index if f.kind == "E" else None,
                                           vertex=f.index if f.kind == "V" else None, at=g.fractions[k],
                                           point=tuple(map(float, point)), direction=tuple(map(float, d)),
                                           torque=_cross(point - center, d), force=force, extras=extras)
    return tuple(out)


def _row(rank: int, s: Solved, ctx: Ctx) -> RankedGrip:
    g = s.grip
    total, largest = g.forces(ctx.weight, ctx.mu) if g is not None else (None, None)
    return RankedGrip(rank, s.candidate.label, total, largest, s.check.method, s.check.value, s.check.agrees,
                      g.clearance() if g is not None else None)


#: G closer than this to a vertex (relative to the part's diameter) counts as on the vertex.
ON_VERTEX = 1e-9


def _refuse_g_on_vertex(problem) -> None:
    """G on a vertex of the part has no optimal grip: the force only approaches its infimum as the
    contacts close in on that corner, where the contact triangle (and lambda) degenerates.  Reporting
    any attained value there would be wrong (issue 8 item 6), so the input is refused, saying why."""
    poly = problem.polygon
    d = [float(np.linalg.norm(poly.vertex(j) - np.asarray(problem.center, dtype=float))) for j in range(poly.n)]
    j = int(np.argmin(d))
    if d[j] <= ON_VERTEX * poly.diameter:
        inf = _corner_infimum(problem, j)
        about = f" (about {inf:.5g}, sampled on a ring of radius 1e-7 part diameters)" if inf else ""
        raise InputError(f"the centre of mass lies on vertex {j} of the part: a three-finger grip has no "
                         f"minimum force there; the total force's infimum{about} is only approached as the "
                         "contacts close in on that corner; give a centre of mass off the part's vertices",
                         key="object.center_of_mass")


def _corner_infimum(problem, j: int) -> float | None:
    """Least total force of edge triples with both edges at vertex j, H on a tiny ring
    around G: an estimate of the infimum reported with the refusal (None: no such triple)."""
    from optigrip.formulations.prehension.analytic import triple_quality

    poly, spec = problem.polygon, problem.spec
    frame = frame_for(poly, problem.center)
    edges, _ = all_features(poly, frame, spec.margin)
    at = {f.index: f for f in edges}
    a, b = (j - 1) % poly.n, j
    if a not in at or b not in at:
        return None
    phi = np.linspace(0.0, 2 * np.pi, 20001)
    H = 1e-7 * np.c_[np.cos(phi), np.sin(phi)]
    best = 0.0
    for f in edges:
        if f.index not in (a, b):
            best = max(best, float(triple_quality((at[a], at[b], f), H)[0].max()))
    return spec.weight / (spec.friction * best) if best > 0 else None


def solve(problem, settings) -> Result:
    """Solve a prehension problem: fixed contacts or the whole-polygon search; cross-checked."""
    t0 = time.perf_counter()
    _refuse_g_on_vertex(problem)
    poly, spec = problem.polygon, problem.spec
    frame = frame_for(poly, problem.center)
    ctx = _ctx(problem, settings)
    name, sense = objective_for("prehension", spec.objective)
    stats = None
    if spec.contacts is not None:
        ranking = (solve_candidate(_from_contacts(problem, frame), ctx),)
    else:
        edges, vertices = all_features(poly, frame, spec.margin)
        outcome = search(edges, vertices, anti_parallel(edges), ctx, SearchContext.from_settings(settings))
        ranking, stats = outcome.ranking, outcome.stats
    sols = [sol for s in ranking for sol in s.solutions] + (list(outcome.other_solutions)
                                                           if spec.contacts is None else [])
    best = ranking[0] if ranking else None
    summary = ranked = search_details = None
    if best is None or best.grip is None:
        proven = best is None or (best.check.agrees and best.reference.Q <= 0)
        status, fingers, value = ("infeasible" if proven else "failed"), (), None
        check = best.check if best is not None else None
    else:
        status = "optimal"
        fingers = _fingers(best, ctx, frame, problem.center)
        value = ctx.value(best.grip)
        check = best.check
        g = best.grip
        total, largest = g.forces(spec.weight, spec.friction)
        summary = GripSummary(None if g.H is None else tuple(map(float, frame.to_world(g.H))),
                              "antiparallel" if best.candidate.kind == "pair" else "triple", best.candidate.label,
                              total, largest, any(sd is not None and sd < 0 for sd in g.sides))
    if check is None:
        check = Check("none", None, True, {"reason": "no feature triple or anti-parallel pair"})
    if spec.contacts is None:
        ranked = tuple(_row(k + 1, s, ctx) for k, s in enumerate(ranking))
        best_value = value if value is not None else np.inf
        outcome = replace(outcome, details={**outcome.details, **certify.verify(
            edges, vertices, outcome, spec.objective, best_value, spec.weight / spec.friction)})
        search_details = outcome.details
        check = _search_check(check, outcome)
    chosen = best.grip.solution if best is not None and best.grip is not None else None
    info = SolverInfo(settings.solver, chosen.raw_status if chosen is not None else "not run",
                      sum(s.iterations for s in sols), time.perf_counter() - t0, len(sols))
    return Result(name=problem.name, problem="prehension", status=status, objective=Objective(name, sense, value),
                  fingers=fingers, check=check, solver=info, search=stats,
                  extras=PrehensionExtras(spec.weight / spec.friction, summary, ranked, search_details))


def _search_check(check: Check, outcome) -> Check:
    """The winner's check extended by the search's certificate: the counts, and whether any candidate
    that failed to solve has a lower bound that could beat the answer (then the check disagrees)."""
    st, d = outcome.stats, outcome.details
    details = {**check.details, "search": {"candidates": st.candidates, "pruned_by_bound": st.pruned_by_bound,
                                            "solved": st.solved, "failed": st.failed, "bound_gap": st.bound_gap,
                                            "exhaustive": st.exhaustive, "certified": d["certified"],
                                            "verified": d.get("verified")}}
    if st.failed_candidates:
        details["search"]["failed_candidates"] = list(st.failed_candidates)
    agrees = check.agrees and d["certified"] and d.get("verified") is not False
    return Check(check.method, check.value, agrees, details)


def nlps(problem):
    """The compiled structures this problem uses, each with one representative instance."""
    poly, spec = problem.polygon, problem.spec
    frame = frame_for(poly, problem.center)
    if spec.contacts is not None:
        cands = [_from_contacts(problem, frame)]
    else:
        edges, vertices = all_features(poly, frame, spec.margin)
        cands = candidates(edges, vertices, poly.anti_parallel_pairs)
    out = {}
    for cand in cands:
        key = structure(cand, spec.objective).key
        if key in out:
            continue
        if cand.kind == "pair":
            x0 = pair_start(cand)
            inst = None if x0 is None else pair_instance(cand, x0, spec.objective)
        else:
            found = seeds(cand.features, spec.objective)
            inst = triple_instance(cand, found[0][1], spec.objective) if found else None
        if inst is not None:
            out[key] = (structure(cand, spec.objective), inst)
    return list(out.values())



def attempts(solver: str, options=None):
    """The ordered attempts (plugin, tuned options, fallbacks) this family runs for one of its NLPs."""
    from optigrip.formulations.prehension.options import nlp_attempts

    return nlp_attempts(solver, options or {})
