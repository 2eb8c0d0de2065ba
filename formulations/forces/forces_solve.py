"""``contact-forces`` solved: Ipopt on the force NLP (stacked over many loads and over the polar's
directions, through the backend), cross-checked by HiGHS on the LP and by its dual; infeasibility only
from the Farkas direction, never from Ipopt (docs/theory.md §7)."""
from __future__ import annotations

import numpy as np

from optigrip.formulations.agreement import RTOL, agree
from optigrip.formulations.backend import Instance, solve_stacked
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.forces.contacts import Contacts, cross2, from_fingers
from optigrip.formulations.forces.extras import ContactForce, ForcesExtras, LoadAnswer, Polar
from optigrip.formulations.forces.loads import DUAL_TOL, force_lp, polar_lp
from optigrip.formulations.forces.nlp import force_nlp, polar_nlp
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SolverInfo

#: A contact is on its cone's edge when ``|ft| ≥ μ fn (1 − ON_EDGE)`` (and pushes: ``fn`` above round-off).
ON_EDGE = 1e-6


def contacts_of(problem) -> Contacts:
    """The grasp's contacts; the ones without their own ``friction`` take the problem's μ."""
    spec = problem.spec
    c = from_fingers(problem.polygon, problem.center, spec.fingers)
    mu = float(spec.friction)
    return Contacts(c.points, c.normals, c.tangents, tuple(mu if f is None else f for f in c.friction), c.center,
                    c.edges, c.at)


def load_wrench(load, center) -> np.ndarray:
    """``[fx, fy, torque about G]`` of a load spec."""
    if load.wrench is not None:
        return np.array(load.wrench, dtype=float)
    f = np.array(load.force, dtype=float)
    at = np.asarray(center, float) if load.at is None else np.array(load.at, dtype=float)
    return np.r_[f, cross2(at - center, f)]


def params(contacts: Contacts, lam: float, w) -> np.ndarray:
    """The force / polar NLP's parameters (per contact ``n, t, λτ_n, λτ_t, μ``; then the load, torque × λ)."""
    rows = []
    for i in range(contacts.k):
        n, t, r = contacts.normals[i], contacts.tangents[i], contacts.arms[i]
        rows += [n[0], n[1], t[0], t[1], lam * cross2(r, n), lam * cross2(r, t), contacts.friction[i]]
    return np.r_[rows, w[0], w[1], lam * w[2]]


def instance(contacts, lam, w, objective, start=None) -> Instance:
    k = contacts.k
    x0 = np.r_[np.ones(k), np.zeros(k)] if start is None else start
    lbx, ubx = np.r_[np.zeros(k), np.full(k, -np.inf)], np.full(2 * k, np.inf)
    if objective == "max":
        x0, lbx, ubx = np.r_[x0, x0[:k].max()], np.r_[lbx, -np.inf], np.r_[ubx, np.inf]
    return Instance(params(contacts, lam, w), x0, lbx, ubx)


def answer(contacts, lam, W, owner, w, objective, sol) -> tuple[LoadAnswer, dict, bool]:
    """One load: HiGHS's LP and dual against Ipopt's answer; ``(record, details, agrees)``."""
    ws = np.r_[w[:2], lam * w[2]]
    lp = force_lp(W, owner, ws, objective)
    scale = float(np.linalg.norm(w[:2]) + abs(lam * w[2]))
    if lp.status == "infeasible":
        ok = bool(lp.dual_violation <= DUAL_TOL * scale and lp.farkas_margin > DUAL_TOL * scale)
        rec = LoadAnswer(tuple(map(float, w)), "infeasible", None, None,
                         tuple(map(float, lp.u)), None)
        return rec, {"lp": "infeasible", "farkas_margin": lp.farkas_margin, "farkas_violation": lp.dual_violation,
                     "separating_direction": lp.u}, ok
    if lp.status != "optimal":
        return LoadAnswer(tuple(map(float, w)), "failed", None, None, None, None), {"lp": lp.status}, False
    nlp_value = float(sol.f) if sol is not None and sol.ok else None
    fn_nlp = sol.x[:contacts.k] if nlp_value is not None else None
    ok = (nlp_value is not None and agree(nlp_value, lp.value, RTOL) and agree(lp.dual_value, lp.value, RTOL)
          and lp.dual_violation <= DUAL_TOL * max(1.0, float(np.abs(lp.u).max())))
    rec = LoadAnswer(tuple(map(float, w)), "optimal" if nlp_value is not None else "failed", nlp_value,
                     lp.dual_value, tuple(map(float, lp.u)), None if fn_nlp is None else tuple(map(float, fn_nlp)))
    det = {"lp": lp.value, "dual": lp.dual_value, "dual_violation": lp.dual_violation, "nlp": nlp_value,
           "dual_direction": lp.u}
    if lp.beta is not None:
        det["dual_beta"] = lp.beta
    return rec, det, bool(ok)


def _fingers(contacts: Contacts, sol) -> tuple[Finger, ...]:
    k = contacts.k
    fn = np.maximum(sol.x[:k], 0.0) if sol is not None and sol.ok else np.full(k, np.nan)
    ft = sol.x[k:2 * k] if sol is not None and sol.ok else np.full(k, np.nan)
    cones = contacts.cone_edges(0.0)
    out = []
    top = float(np.nanmax(fn)) if np.isfinite(fn).any() else 0.0
    for i in range(k):
        n, t, mu = contacts.normals[i], contacts.tangents[i], contacts.friction[i]
        f = fn[i] * n + ft[i] * t
        pushes = bool(np.isfinite(fn[i]) and fn[i] > 1e-7 * max(top, 1e-300))
        edge = pushes and (mu == 0 or abs(ft[i]) >= mu * fn[i] * (1 - ON_EDGE))
        extra = ContactForce((float(f[0]), float(f[1])), float(fn[i]), float(ft[i]), float(mu), bool(edge),
                             tuple(tuple(map(float, e)) for e in cones[i]))
        out.append(Finger(contacts.edges[i], None, contacts.at[i], tuple(map(float, contacts.points[i])),
                          tuple(map(float, n)), float(cross2(contacts.arms[i], n)), float(fn[i]), extras=extra))
    return tuple(out)


def _polar(problem, settings, contacts, lam, W, owner, point):
    spec = problem.spec.polar
    ang = 2 * np.pi * np.arange(spec.directions) / spec.directions
    k = contacts.k
    r = np.asarray(point, float) - contacts.center
    insts, refs = [], []
    for a in ang:
        d = np.array([np.cos(a), np.sin(a)])
        wu = np.r_[d, cross2(r, d)]
        refs.append(polar_lp(W, owner, np.r_[d, lam * wu[2]], spec.force_limit))
        insts.append(Instance(params(contacts, lam, wu), np.r_[np.full(k, 0.5 * spec.force_limit), np.zeros(k), 0.0],
                              np.r_[np.zeros(k), np.full(k, -np.inf), 0.0],
                              np.r_[np.full(k, spec.force_limit), np.full(k, np.inf), np.inf]))
    if settings.solver == "ipopt":
        sols = solve_stacked(polar_nlp(k), insts)
    else:
        sols = [nlp_solve(polar_nlp(k), i, settings.solver, settings.options) for i in insts]
    vals = [float(s.x[-1]) if s.ok else float("nan") for s in sols]
    ok = all(rf is not None and agree(v, rf, RTOL, spec.force_limit) for v, rf in zip(vals, refs))
    return Polar(tuple(map(float, point)), float(spec.force_limit), tuple(map(float, ang)), tuple(vals),
                 tuple(float("nan") if rf is None else rf for rf in refs)), ok, sols


def solve_forces(problem, settings) -> Result:
    """Optimal contact forces for the load(s), their certificates, and the resistance polar if asked."""
    spec = problem.spec
    contacts = contacts_of(problem)
    lam = 1.0 / contacts.scale()
    W, owner = contacts.primitive(0.0, lam)  # every contact at its own μ (the problem's filled in)
    loads = [spec.load] if spec.load is not None else list(spec.loads)
    wrenches = [load_wrench(ld, contacts.center) for ld in loads]
    nlp = force_nlp(contacts.k, spec.objective)
    insts = [instance(contacts, lam, w, spec.objective) for w in wrenches]
    if len(insts) > 1 and settings.solver == "ipopt":
        sols = solve_stacked(nlp, insts)
    else:
        sols = [nlp_solve(nlp, i, settings.solver, settings.options) for i in insts]
    recs, dets, oks = zip(*(answer(contacts, lam, W, owner, w, spec.objective, s) for w, s in zip(wrenches, sols)))
    infeasible = [i for i, r in enumerate(recs) if r.status == "infeasible"]
    values = [r.value if r.value is not None else -np.inf for r in recs]
    worst = int(np.argmax(values)) if not infeasible else infeasible[0]
    polar, polar_ok, psols = None, True, []
    if spec.polar is not None:
        point = loads[0].at if loads[0].force is not None and loads[0].at is not None else contacts.center
        polar, polar_ok, psols = _polar(problem, settings, contacts, lam, W, owner, point)
    ex = ForcesExtras(spec.objective, float(spec.friction), tuple(recs), worst, polar)
    if infeasible:
        status = "infeasible" if all(oks[i] for i in infeasible) else "failed"
    else:
        status = "optimal" if all(r.status == "optimal" for r in recs) else "failed"
    agrees = all(oks) and polar_ok
    details = dict(dets[worst])
    details.update({"loads": len(loads), "loads_agreeing": int(sum(oks))})
    if polar is not None:
        details["polar_agrees"] = polar_ok
    check = Check("highs-lp+lp-dual" + ("+farkas" if infeasible else ""),
                  details.get("lp") if not infeasible else None, bool(agrees), details)
    name, sense = objective_for(problem.kind, spec.objective)
    all_sols = list(sols) + list(psols)
    s0 = sols[worst]
    info = SolverInfo(s0.solver, s0.raw_status, sum(s.iterations for s in sols), sum(s.seconds for s in all_sols),
                      len(all_sols))
    value = recs[worst].value if status == "optimal" else None
    # the dual's value bounds every balancing force system from below (weak duality): the objective's bound
    bound = recs[worst].dual_value if status == "optimal" else None
    fingers = _fingers(contacts, sols[worst]) if status == "optimal" else ()
    return Result(problem.name, problem.kind, status, Objective(name, sense, value, bound), fingers, check, info, ex)
