"""Contact regions (docs/theory.md §5): the longest intervals, one per finger, on which every grip has ε ≥ t.

Per edge assignment: the edges' best ε by bisection over SOC feasibility (:mod:`.certificate`), the level
``t`` (given, or a fraction of that best ε), and the longest regions at ``t`` by one SOCP per closure
orientation — exact and global, by the corner theorem.  The search over edge assignments runs on the
shared driver (:mod:`optigrip.formulations.search`), ranked by that value, bounded by the edges' lengths.
The winner is then solved as the epigraph NLP (:mod:`.nlp`, Ipopt) from a start of zero length, and
cross-checked: the NLP's value against the SOCP's, and the regions' two corners scored by qhull and by the
exact candidate-normal evaluator, both at least ``t``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from optigrip.formulations.agreement import RTOL, agree
from optigrip.formulations.backend import Instance
from optigrip.formulations.backend import solve as solve_nlp
from optigrip.formulations.contact_regions import certificate, nlp
from optigrip.formulations.contact_regions.extras import ContactRegionsExtras, RankedAssignment, Region
from optigrip.formulations.contact_regions.faces import AffineFaces, affine_faces
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.formulations.friction.geometry import Grip, contact, make_grip
from optigrip.formulations.robust import corners
from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.models.closure import multisets
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo
from optigrip.models.wrench import TorqueWeight, resolve_torque_weight

#: The corners' ε may fall short of ``t`` by this much relative to ``t`` (the SOCP's own tolerance).
LEVEL_RTOL = 1e-6


@dataclass(frozen=True)
class Candidate:
    """One edge assignment solved by its certificates."""

    edges: tuple[int, ...]
    grip: Grip
    faces: AffineFaces
    lengths: np.ndarray
    best: certificate.Optimum | None
    level: float | None
    regions: certificate.Regions | None


def _lambda(problem) -> float:
    return resolve_torque_weight(problem.spec.torque_weight, problem.polygon, problem.center)


def _lambda_record(problem, lam: float) -> TorqueWeight:
    return TorqueWeight.of(problem.spec.torque_weight, problem.polygon, problem.center, lam)


def assignments(problem) -> list[tuple[int, ...]]:
    """The edge assignments to try: the given ``edges``, else every pair (friction) or 4-multiset with ≥ 3
    distinct edges (frictionless), each edge with room for a finger."""
    spec, poly = problem.spec, problem.polygon
    if spec.edges is not None:
        return [tuple(int(e) for e in spec.edges)]
    room = [e for e in range(poly.n) if poly.fraction_interval(e, spec.margin) is not None]
    if spec.contacts == 2:
        return [tuple(c) for c in combinations(room, 2)]
    return [tuple(room[i] for i in c) for c in multisets(len(room), 4, 3)]


def bound(problem, edges) -> float:
    """A valid upper bound of the value: the usable length of the shortest edge (``min_length``) or their sum."""
    poly, margin = problem.polygon, problem.spec.margin
    usable = [poly.edge_length(e) - 2 * margin for e in edges]
    return float(min(usable) if problem.spec.objective == "min_length" else sum(usable))


def candidate(problem, edges, need_best: bool = True) -> Candidate:
    """The certificates of one assignment: best ε (when the level needs it), the level, the SOCP regions."""
    spec, poly = problem.spec, problem.polygon
    grip = make_grip([contact(poly, e, spec.margin) for e in edges], float(spec.friction), _lambda(problem),
                     problem.center)
    faces = affine_faces(grip)
    lengths = np.array([poly.edge_length(e) for e in edges])
    rule, value = spec.level
    best = None
    if need_best or rule == "fraction":
        t_max = float(np.linalg.norm(grip.D, axis=1).max())
        best = certificate.best_epsilon(faces, grip.lo, grip.hi, t_max)
    if rule == "fraction":
        level = None if best.lower is None else value * best.lower
    else:
        level = value
    regions = None if level is None else certificate.longest_regions(faces, lengths, grip.lo, grip.hi, level,
                                                                     spec.objective)
    return Candidate(tuple(edges), grip, faces, lengths, best, level, regions)


def search(problem, settings):
    """Every assignment on the shared driver, best bound first; top K by the SOCP's value."""
    edges = assignments(problem)
    items = np.arange(len(edges))

    def solve_picks(picks):
        out = []
        for p in picks:
            c = candidate(problem, edges[int(p.item)], need_best=False)
            if c.regions is None:
                out.append(Solved(None, status="proved", payload=c))  # no closure, or the level is out of reach
            else:
                out.append(Solved(c.regions.value, payload=c))
        return out

    ctx = SearchContext.from_settings(settings, label="contact regions")
    bounds = np.array([bound(problem, e) for e in edges])
    return best_first([Block(items, bounds)], solve_picks, ctx, sense="max")


def instance(problem, c: Candidate) -> Instance:
    """The NLP's numbers for a solved candidate: its level and orientation, started at zero length at a grip
    of quality ≥ t (the level's SOC witness)."""
    s = c.regions.orientation
    start = certificate.level_feasible(c.faces, s, c.level, c.grip.lo, c.grip.hi)
    if start is None:
        start = 0.5 * (c.regions.lo + c.regions.hi)
    p = np.r_[np.column_stack([c.grip.D, c.grip.Z0, c.grip.Z1]).reshape(-1), c.lengths / c.lengths.max(),
              c.level, s]
    return Instance(p, np.r_[start, start, 0.0], np.r_[c.grip.lo, c.grip.lo, -np.inf],
                    np.r_[c.grip.hi, c.grip.hi, np.inf])


def nlp_regions(problem, c: Candidate, settings):
    """The epigraph NLP of the candidate (:func:`instance`), its regions and value."""
    k = len(c.edges)
    structure = nlp.build(k, problem.spec.objective)
    sol = solve_nlp(structure, instance(problem, c), settings.solver, settings.options)
    a, b = np.clip(sol.x[:k], c.grip.lo, c.grip.hi), np.clip(sol.x[k:2 * k], c.grip.lo, c.grip.hi)
    b = np.maximum(a, b)
    if problem.spec.objective == "min_length":  # every region the shortest one's length, about its centre
        ell = float(np.min((b - a) * c.lengths))
        mid, half = 0.5 * (a + b), 0.5 * ell / c.lengths
        a, b = mid - half, mid + half
        value = ell
    else:
        value = float(c.lengths @ (b - a))
    return sol, a, b, value


def _corner_check(c: Candidate, a, b) -> dict:
    """Both corners scored two ways (qhull; the exact candidate normals): the worse must reach t."""
    box = corners.Box(c.grip, np.asarray(a), np.asarray(b), "l1")
    low, high = corners.values(box, np.vstack([a, b]))
    qh = [max(0.0, epsilon_qhull(corners.wrenches(box, x))) for x in (a, b)]
    return {"low": float(low), "high": float(high), "qhull_low": qh[0], "qhull_high": qh[1]}


def solve(problem, settings) -> Result:
    """Solve a contact-regions problem (the family contract)."""
    t0 = time.perf_counter()
    spec, poly = problem.spec, problem.polygon
    name, sense = objective_for(problem.kind, spec.objective)
    rule, given = spec.level
    out = search(problem, settings)
    stats = out.stats
    search_stats = SearchStats(candidates=stats.candidates, pruned_by_bound=stats.pruned, solved=stats.solved,
                               failed=stats.failed, seconds=time.perf_counter() - t0, bound_gap=stats.gap,
                               exhaustive=stats.exhaustive)
    lam = _lambda(problem)
    base = ContactRegionsExtras(float(spec.friction), _lambda_record(problem, lam),
                                given if rule == "at_least" else float("nan"), rule,
                                given if rule == "fraction" else None, None, None)
    info0 = SolverInfo(settings.solver, "not solved", 0, 0.0, 0)
    if not out.top:
        check = Check("SOCP per orientation and assignment", None, stats.certified and stats.failed == 0,
                      {"reason": "no edge assignment has regions at the level: the SOCP is infeasible in both "
                                 "closure orientations for every assignment (no closure, or t above its best ε)"})
        return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check, info0,
                      base, search=search_stats)
    _, top = out.top[0]
    c = candidate(problem, top.payload.edges, need_best=True)  # the winner with its best ε bracket
    sol, a, b, value = nlp_regions(problem, c, settings)
    corner = _corner_check(c, a, b)
    worst_side = "low" if corner["low"] <= corner["high"] else "high"
    worst = min(corner["low"], corner["high"])
    floor = c.level * (1 - LEVEL_RTOL)
    reaches = worst >= floor and min(corner["qhull_low"], corner["qhull_high"]) >= floor
    socp = c.regions.value
    agrees = bool(sol.ok and reaches and agree(value, socp, RTOL, 0.0 if socp > 0 else float(c.lengths.max())))
    details = {"socp": socp, "nlp": value, "level": c.level, "worst_corner_epsilon": worst, **corner,
               "orientation": c.regions.orientation,
               "best_epsilon_lower": c.best.lower, "best_epsilon_upper": c.best.upper,
               "proof": "corner theorem: every grip of the regions is at least the worse corner's ε; the regions "
                        "are the SOCP's global optimum per closure orientation (four primitive wrenches)"}
    fingers = []
    for e, lo, hi, L in zip(c.edges, a, b, c.lengths):
        mid = 0.5 * (lo + hi)
        p0, p1 = poly.point(e, lo), poly.point(e, hi)
        point = poly.point(e, mid)
        d = poly.inward_normal(e)
        tau = float((point - problem.center)[0] * d[1] - (point - problem.center)[1] * d[0])
        fingers.append(Finger(int(e), None, float(mid), tuple(point), tuple(d), tau, None,
                              extras=Region(float(lo), float(hi), (tuple(p0), tuple(p1)), float((hi - lo) * L))))
    wpts = tuple(tuple(poly.point(e, x)) for e, x in zip(c.edges, a if worst_side == "low" else b))
    ranking = tuple(RankedAssignment(i + 1, s.payload.edges, float(s.value), float(s.payload.level),
                                     float("nan") if s.payload.best is None else float(s.payload.best.lower))
                    for i, (_, s) in enumerate(out.top))
    extras = ContactRegionsExtras(float(spec.friction), _lambda_record(problem, lam), float(c.level), rule,
                                  given if rule == "fraction" else None, c.best.lower, c.best.upper, c.edges,
                                  worst_side, worst, (corner["low"], corner["high"]), wpts, ranking)
    check = Check("SOCP certificate + corner ε (qhull, candidate normals)", socp, agrees and stats.certified, details)
    info = SolverInfo(settings.solver, sol.raw_status, sol.iterations, sol.seconds, 1)
    return Result(problem.name, problem.kind, "optimal", Objective(name, sense, value, bound=socp), tuple(fingers),
                  check, info, extras, search=search_stats)


def nlps(problem):
    """The compiled structure and one representative instance: the first assignment with regions."""
    for edges in assignments(problem):
        c = candidate(problem, edges, need_best=False)
        if c.regions is not None:
            return [(nlp.build(len(edges), problem.spec.objective), instance(problem, c))]
    c = candidate(problem, assignments(problem)[0], need_best=False)
    mid = 0.5 * (c.grip.lo + c.grip.hi)
    p = np.r_[np.column_stack([c.grip.D, c.grip.Z0, c.grip.Z1]).reshape(-1), c.lengths / c.lengths.max(), 0.0, 1.0]
    inst = Instance(p, np.r_[mid, mid, 0.0], np.r_[c.grip.lo, c.grip.lo, -np.inf], np.r_[c.grip.hi, c.grip.hi, np.inf])
    return [(nlp.build(len(c.edges), problem.spec.objective), inst)]
