"""General form closure (docs/theory.md §9): four frictionless fingers on edges minimising the worst case over the
load points (every hull vertex of the part, or the given ``load_points``) of the semiclosure value with
torques about the point.

Pipeline: the edge 4-multisets of semiclosure -> the box bound at every load point (``F >= F_v >=`` the
semiclosure torque-box bound with the shifted box; ``F >=`` the bound at G when any point of the part
counts) -> the shared best-first driver, every candidate decided by the bisection certificate over all
load points at once (:mod:`.certificate`; a local solve alone stalls on this max of ratios) -> the best
grip polished by the Ipopt NLP (:mod:`.nlp`) -> cross-checks: the primal LP game (HiGHS) at every load
point, and sampled points inside the hull of the load points never beating the worst one.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from optigrip.formulations.agreement import RTOL, agree, below
from optigrip.formulations.backend import compiled, run
from optigrip.formulations.form_closure import certificate
from optigrip.formulations.form_closure import nlp as formulation
from optigrip.formulations.form_closure.extras import FormClosureExtras, LoadPointValue, RankedGrip
from optigrip.formulations.search import Block, SearchContext, Solved, best_first
from optigrip.formulations.semiclosure import bounds, primal, through_g
from optigrip.formulations.semiclosure.search import Quadruple, admissible, edge_sets, quadruple
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo

#: Points sampled inside the hull of the load points for the interior check.
INTERIOR_SAMPLES = 200


def load_points(problem) -> np.ndarray:
    """``(V, 2)`` load points in the user's frame: the given ones, or the vertices of the part's convex hull."""
    if problem.spec.load_points is not None:
        return np.asarray(problem.spec.load_points, dtype=float)
    from scipy.spatial import ConvexHull

    poly = problem.polygon
    return poly.local[ConvexHull(poly.local).vertices] + poly.origin


@dataclass(frozen=True)
class Candidate:
    """One edge quadruple with its load-point shifts (user's torque units) and torque box."""

    quad: Quadruple
    shift: np.ndarray  # (V, 4)
    lo: np.ndarray
    hi: np.ndarray
    orientations: tuple[int, ...]  # closure possible in the box (sign test at the box corners)
    flat: tuple[float, tuple[int, ...]] | None = None  # best flat grip, only when every load point is G

    @property
    def possible(self) -> bool:
        return bool(self.orientations) or self.flat is not None


def at_center(problem, points) -> bool:
    """Every load point is G (within round-off of the part's size): then the problem is semiclosure and its
    flat grips (fingers pushing through G) count; any other point needs torque."""
    r = np.linalg.norm(np.asarray(points, float) - np.asarray(problem.center, float), axis=1)
    return bool(np.all(r <= 1e-12 * problem.polygon.size))


def candidate(problem, edges, points) -> Candidate:
    poly, G = problem.polygon, problem.center
    quad = quadruple(poly, G, edges, problem.spec.margin)
    a, b = quad.torque_box
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    shift = certificate.shifts(quad.directions, np.asarray(G) - poly.origin, points - poly.origin)
    ok = bounds.closure_possible(np.array([quad.directions]), lo[None] / quad.scale, hi[None] / quad.scale)[0]
    flats = through_g.candidates(quad.directions, lo, hi, problem.spec.objective) if at_center(problem, points) \
        else []
    return Candidate(quad, shift, lo, hi, tuple(s for s, k in zip((1, -1), ok) if k),
                     (float(flats[0][0]), tuple(flats[0][1])) if flats else None)


def lower_bounds(cands, with_center: bool, objective: str) -> np.ndarray:
    """Per candidate ``max_v`` of the semiclosure box bound with the box shifted to ``v`` (and G's own), and
    F0 (the force rows alone: a relaxation of every ``F_v``, attained only by flat grips at G)."""
    if not cands:
        return np.zeros(0)
    d = np.array([c.quad.directions for c in cands])
    rows = [np.zeros((len(cands), 4))] if with_center else []
    out = np.full(len(cands), -np.inf)
    for v in range(cands[0].shift.shape[0]):
        rows.append(np.array([c.shift[v] for c in cands]))
    sc = np.array([c.quad.scale for c in cands])[:, None]
    lo = np.array([c.lo for c in cands]) / sc
    hi = np.array([c.hi for c in cands]) / sc
    for c in rows:
        out = np.maximum(out, bounds.box_bound(d, lo - c / sc, hi - c / sc, objective)[0])
    out = np.maximum(out, bounds.f0(d, objective)[0])  # the torque row dropped: a relaxation at any point
    flat = np.array([np.inf if c.flat is None else c.flat[0] for c in cands])
    return np.minimum(out, flat)  # flat grips (load points at G only) are priced by their closed form


@dataclass(frozen=True)
class Decided:
    """A candidate decided: its best certificate and orientation (``cert`` None: no strict closure in the
    box; ``cert.status == "proved"``: no grip beats the value it was asked to beat)."""

    cand: Candidate
    cert: certificate.Certificate | None
    orientation: int = 0

    @property
    def strict(self) -> float | None:
        """The certified best strict-closure value (None: none)."""
        ok = self.cert is not None and self.cert.torques is not None
        return float(self.cert.upper) if ok else None

    @property
    def is_flat(self) -> bool:
        f = self.cand.flat
        return f is not None and (self.strict is None or f[0] < self.cert.lower)

    @property
    def value(self) -> float | None:
        return self.cand.flat[0] if self.is_flat else self.strict

    @property
    def lower(self) -> float:
        return self.cand.flat[0] if self.is_flat else float(self.cert.lower)

    @property
    def torques(self) -> np.ndarray:
        """The grip's torques (user's units): a flat grip's fingers at torque 0, the others mid-box."""
        if not self.is_flat:
            return self.cert.torques
        mid = 0.5 * (self.cand.lo + self.cand.hi)
        return np.array([0.0 if k in self.cand.flat[1] else mid[k] for k in range(4)])


def decide(c: Candidate, objective: str, beat: float | None = None) -> Decided:
    """The bisection certificate in every closure orientation the box admits; the better one."""
    out = Decided(c, None)
    for s in c.orientations:
        cert = certificate.certify(c.quad.directions, c.lo, c.hi, c.shift, s, objective, beat=beat)
        if cert.torques is not None and (out.strict is None or cert.upper < out.strict):
            out = Decided(c, cert, s)
        elif out.cert is None:
            out = Decided(c, cert, s)
    return out


def fractions(quad: Quadruple, torques) -> np.ndarray:
    """The edge fractions of the torques (user's units), clipped into each finger's interval."""
    t = np.asarray(torques, dtype=float) / quad.scale
    return np.array([np.clip((ti - ln.tau0) / ln.tau1, ln.lo, ln.hi) for ti, ln in zip(t, quad.lines)])


def polish(d: Decided, objective: str, solver: str, options) -> tuple[float, np.ndarray, object]:
    """Ipopt on the epigraph NLP started at the certificate's grip: ``(exact value, fractions, solution)``
    of the grip it returns (the certificate's grip when the NLP does not improve on it)."""
    c = d.cand
    if d.is_flat:  # no NLP: the flat grip's closed form, priced at the grip by the primal game
        at = fractions(c.quad, d.torques)
        return float(primal.game(c.quad.directions, c.quad.torques(at), objective).value), at, None
    nlp = formulation.build(objective, c.shift.shape[0])
    fn = compiled(nlp, solver, options)
    p = formulation.parameters(c.quad.directions, c.lo, c.hi, d.orientation, c.shift)
    tau0 = c.quad.torques(fractions(c.quad, d.cert.torques))
    v0 = certificate.value(c.quad.directions, tau0, c.shift, d.orientation, objective)
    from optigrip.formulations.semiclosure.certificate import signed_det

    w = [np.r_[dd, t] for dd, t in zip(c.quad.directions, tau0)]
    det_sum = d.orientation * sum(signed_det(w, m) for m in range(4))
    sol = run(fn, nlp, formulation.instance(objective, p, tau0, det_sum, v0), solver)
    if np.all(np.isfinite(sol.x)) and sol.x[4] > 0:
        at = fractions(c.quad, formulation.torques(sol.x))
        v = certificate.value(c.quad.directions, c.quad.torques(at), c.shift, d.orientation, objective)
        if v < v0:
            return v, at, sol
    return v0, fractions(c.quad, d.cert.torques), sol


def search(problem, settings, points):
    """``(outcome, candidates, no-closure count)`` of the certified best-first search over edge quadruples."""
    spec = problem.spec
    objective = spec.objective
    sets = edge_sets(problem.polygon, spec.edges, spec.margin)
    cands = [candidate(problem, es, points) for es in sets]
    closing = [c for c in cands if c.possible]
    lbs = lower_bounds(closing, spec.load_points is None, objective)

    def solve(picks):
        out = []
        for pk in picks:
            d = decide(pk.item, objective, pk.kth)
            if d.value is None:
                out.append(Solved(None, key=pk.item.quad.edges, nlps=0, status="proved", payload=d))
            else:
                out.append(Solved(d.value, key=pk.item.quad.edges, nlps=0, payload=d))
        return out

    ctx = SearchContext.from_settings(settings, label="form-closure: candidate quadruples")
    outcome = best_first([Block(closing, lbs)], solve, ctx, sense="min")
    return outcome, len(cands), len(cands) - len(closing)


def interior_check(directions, torques, center, points, orientation: int, objective: str, worst: float):
    """``(largest sampled value, samples)``: points inside the hull of the load points (random convex
    combinations, fixed seed) priced in closed form; none may beat the worst load point."""
    rng = np.random.default_rng(0)
    wts = rng.dirichlet(np.ones(len(points)), size=INTERIOR_SAMPLES)
    inner = wts @ points
    shift = certificate.shifts(directions, center, inner)
    vals = certificate.values(directions, torques, shift, orientation, objective)
    return float(np.max(vals)), len(inner)


def nlps(problem):
    """The compiled structure of the objective at this problem's number of load points, and one instance."""
    objective = problem.spec.objective
    points = load_points(problem)
    es = (edge_sets(problem.polygon, problem.spec.edges, problem.spec.margin) or [(0, 1, 2, 3)])[0]
    c = candidate(problem, es, points)
    s = c.orientations[0] if c.orientations else 1
    p = formulation.parameters(c.quad.directions, c.lo, c.hi, s, c.shift)
    tau = 0.5 * (c.lo + c.hi)
    return [(formulation.build(objective, len(points)), formulation.instance(objective, p, tau, 1.0, np.inf))]


def _empty(problem, name, sense, status, check, cands, no_closure, stats) -> Result:
    return Result(problem.name, "form-closure", status, Objective(name, sense, None), (), check,
                  SolverInfo("bisection", "none", 0, 0.0, 0), FormClosureExtras(cands, no_closure), search=stats)


def solve(problem, settings) -> Result:
    """Search (or solve the fixed ``edges``), certify, cross-check and report in the user's terms."""
    spec, poly, G = problem.spec, problem.polygon, np.asarray(problem.center, dtype=float)
    objective = spec.objective
    name, sense = objective_for("form-closure", objective)
    t0 = time.perf_counter()
    points = load_points(problem)
    outcome, n_cand, no_closure = search(problem, settings, points)
    st = outcome.stats
    stats = SearchStats(candidates=n_cand, pruned_by_bound=st.pruned, solved=st.solved, failed=st.failed,
                        seconds=time.perf_counter() - t0, bound_gap=st.gap, exhaustive=st.exhaustive)
    if n_cand == 0:
        room = admissible(poly, spec.margin)
        return _empty(problem, name, sense, "infeasible", Check(
            "margin", None, True, {"proof": f"margin {spec.margin} leaves room on {len(room)} edge(s) {room}; "
                                            "four fingers need at least three distinct edges"}),
            n_cand, no_closure, stats)
    if not outcome.top:
        return _empty(problem, name, sense, "infeasible", Check(
            "closure-sign-test+socp", None, True,
            {"proof": "no quadruple admits strict closure in its torque box (sign test at the box corners, or "
                      "the certificate's SOCP has no ray with sum s D = 1); flat grips resist no force off G",
             "no_closure": no_closure, "proved_by_socp": st.proved}), n_cand, no_closure, stats)

    best: Decided = outcome.top[0][1].payload
    c = best.cand
    value, at, sol = polish(best, objective, settings.solver, settings.options)
    torques = c.quad.torques(at)
    local_pts, local_g = points - poly.origin, G - poly.origin
    games = [primal.game(c.quad.directions, torques - cv, objective) for cv in c.shift]
    per_point = tuple(LoadPointValue(tuple(float(x) for x in p), float(g.value), tuple(float(x) for x in g.direction))
                      for p, g in zip(points, games))
    worst = int(np.argmax([g.value for g in games]))
    primal_value = float(games[worst].value)
    agrees = agree(value, primal_value)
    cert = best.cert
    details = {"primal_lp_worst": primal_value, "primal_lps": sum(g.lps for g in games),
               "load_points": len(points), "nlp": value, "nlp_status": "none" if sol is None else sol.raw_status}
    if cert is not None:
        details.update({"certificate": cert.upper, "certificate_lower": cert.lower,
                        "certificate_steps": cert.steps, "certificate_status": cert.status})
    if best.is_flat:  # every load point is G: semiclosure's flat grip, priced in closed form
        details["flat_grip"] = {"value": best.cand.flat[0], "fingers_through_G": list(best.cand.flat[1])}
        agrees = agrees and agree(value, best.cand.flat[0])
        n_inner, inner = 0, -np.inf
    else:
        agrees = agrees and cert.status == "converged" and not below(value, cert.lower, RTOL) \
            and agree(value, cert.upper)
        inner, n_inner = interior_check(c.quad.directions, torques, local_g, local_pts, best.orientation,
                                        objective, primal_value)
    details.update({"interior_samples": n_inner, "interior_max": inner})
    agrees = agrees and not below(primal_value, inner, RTOL)  # an inner point beating the worst vertex
    ranking = []
    for rank, (_, s) in enumerate(outcome.top[: max(settings.top, 1)], start=1):
        d: Decided = s.payload
        ranking.append(RankedGrip(rank, tuple(d.cand.quad.edges), float(d.value), float(d.lower), d.orientation,
                                  tuple(float(a) for a in fractions(d.cand.quad, d.torques))))
    details["search"] = {"candidates": n_cand, "no_closure": no_closure, "pruned_by_bound": st.pruned,
                         "decided_by_certificate": st.solved, "proved_by_socp": st.proved,
                         "best_discarded_bound": st.best_discarded, "certified": st.certified}
    agrees = agrees and st.certified and not st.failed
    lower = float(min(best.lower, np.inf if st.best_discarded is None else st.best_discarded))
    forces = games[worst].forces
    fingers = tuple(
        Finger(edge=e, vertex=None, at=float(a), point=tuple(float(x) for x in poly.point(e, a)),
               direction=tuple(float(x) for x in dd), torque=float(t), force=None if forces is None else float(f))
        for e, a, dd, t, f in zip(c.quad.edges, at, c.quad.directions, torques,
                                  forces if forces is not None else [None] * 4))
    extra = FormClosureExtras(n_cand, no_closure, tuple(c.quad.edges), best.orientation, per_point[worst].point,
                              per_point[worst].direction, per_point, tuple(ranking[: settings.top]),
                              spec.load_points is not None)
    info = SolverInfo(settings.solver, sol.raw_status, sol.iterations, sol.seconds, 1) if sol is not None \
        else SolverInfo("closed-form", "flat grip (fingers through G)", 0, 0.0, 0)
    stats = SearchStats(candidates=n_cand, pruned_by_bound=st.pruned, solved=st.solved, failed=st.failed,
                        seconds=time.perf_counter() - t0, bound_gap=st.gap, exhaustive=st.exhaustive)
    return Result(problem.name, "form-closure", "optimal", Objective(name, sense, value), fingers,
                  Check("certificate+primal-lp-per-point+interior-samples", best.value, bool(agrees), details,
                        lower=lower, upper=value), info, extra, search=stats)
