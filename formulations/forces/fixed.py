"""``friction-requirement`` for fixed contacts: μ* by bisection (and Nguyen's closed form for two
contacts), the lifted NLP by Ipopt from the LP's internal force, the certificate, the ε curve, and the
result (docs/theory.md §7)."""
from __future__ import annotations

import numpy as np

from optigrip.formulations.agreement import BRACKET_RTOL, RTOL, agree
from optigrip.formulations.backend import Instance, Solution
from optigrip.formulations.backend import solve as nlp_solve
from optigrip.formulations.forces.contacts import Contacts, cross2
from optigrip.formulations.forces.lp import closure
from optigrip.formulations.forces.nlp import REQ_PER, requirement_nlp
from optigrip.formulations.forces.requirement import Requirement, lam_of

#: μ is dimensionless with values of order 0.1–1: agreement bands are ``rtol·(|μ| + MU_SCALE)``, so two μ
#: agree to 1e-8 (BRACKET_RTOL) or 1e-7 (RTOL) near zero — the closure LP's own resolution there (its
#: margin δ of unit wrenches is decided at 1e-12; two cone edges 1e-9 apart blur into one).
MU_SCALE = 1e-2
#: Points of the ε(μ) curve.
CURVE_POINTS = 25


def req_params(contacts: Contacts, starts=None, vectors=None, lo=None, hi=None) -> np.ndarray:
    """The requirement NLP's parameters; fixed contacts by default (``g`` pinned to 0 at the point)."""
    k = contacts.k
    lam = lam_of(contacts)
    S = contacts.points if starts is None else np.asarray(starts, float)
    V = np.zeros((k, 2)) if vectors is None else np.asarray(vectors, float)
    lo = np.zeros(k) if lo is None else np.asarray(lo, float)
    hi = np.zeros(k) if hi is None else np.asarray(hi, float)
    rows = []
    for i in range(k):
        n, t, r = contacts.normals[i], contacts.tangents[i], S[i] - contacts.center
        own = contacts.friction[i]
        rows.append([n[0], n[1], t[0], t[1], lam * cross2(r, n), lam * cross2(r, t), lam * cross2(V[i], n),
                     lo[i], hi[i], 1.0 if own is None else 0.0, 0.0 if own is None else own])
    out = np.array(rows, dtype=float).ravel()
    assert out.size == REQ_PER * k
    return out


def internal_force(contacts: Contacts, mu: float) -> np.ndarray:
    """``[fn, ft]`` (2k) of the closure LP's strictly positive weights at ``mu``, ``Σ fn = 1``."""
    W, owner = contacts.primitive(mu, lam_of(contacts))
    c = closure(W)
    a = np.maximum(c.alpha, 0.0) / np.linalg.norm(W, axis=1)
    fn, ft = np.zeros(contacts.k), np.zeros(contacts.k)
    for j, i in enumerate(owner):
        d = W[j, :2]
        fn[i] += a[j] * float(np.dot(d, contacts.normals[i]))
        ft[i] += a[j] * float(np.dot(d, contacts.tangents[i]))
    s = fn.sum() or 1.0
    return np.r_[fn, ft] / s


def req_instance(contacts: Contacts, p: np.ndarray, fn0, ft0, g0, mu0: float, lo=None, hi=None) -> Instance:
    k = contacts.k
    ft_lo = np.array([0.0 if f == 0 else -np.inf for f in contacts.friction])
    ft_hi = -ft_lo
    return Instance(p=p, x0=np.r_[fn0, ft0, g0, mu0],
                    lbx=np.r_[np.zeros(k), ft_lo, np.full(k, -np.inf), 0.0],
                    ubx=np.r_[np.ones(k), ft_hi, np.full(k, np.inf), np.inf])


def polish_fixed(contacts: Contacts, mu_start: float, solver: str, options=None) -> Solution:
    """Ipopt on the requirement NLP of fixed contacts, started from the LP's internal force at ``mu_start``."""
    f0 = internal_force(contacts, mu_start)
    inst = req_instance(contacts, req_params(contacts), f0[:contacts.k], f0[contacts.k:], np.zeros(contacts.k),
                        mu_start)
    return nlp_solve(requirement_nlp(contacts.k), inst, solver, options)


def epsilon_curve(contacts: Contacts, mu_star: float, mu_top: float, lam: float) -> tuple[tuple[float, float], ...]:
    """``(μ, ε)`` from μ* to ``mu_top`` (L1 ε of the primitive wrenches with weight λ, by qhull)."""
    from optigrip.formulations.friction.geometry import epsilon_qhull

    if not np.isfinite(mu_star) or mu_top <= mu_star:
        return ()
    out = []
    for mu in np.linspace(mu_star, mu_top, CURVE_POINTS):
        W, _ = contacts.primitive(float(mu), lam)
        out.append((float(mu), max(epsilon_qhull(W, "l1", 2), 0.0)))
    return tuple(out)


def check_of(req: Requirement, nlp_mu: float | None, sol_ok: bool) -> tuple[bool, dict, str]:
    """Agreement of the NLP's μ with the bisection, of the closed form with the bisection, and the
    certificate; returns ``(agrees, details, method)``."""
    details = {"bisection": {"lower": req.lower, "upper": req.upper, "steps": req.steps},
               "closed_form": req.closed_form, "nlp": nlp_mu, "certificate": req.certificate}
    method = "bisection(closure-lp)+certificate"
    ok = bool(req.certificate["holds"])
    if req.closed_form is not None:
        method += "+nguyen"
        both_inf = not np.isfinite(req.closed_form) and not np.isfinite(req.upper)
        ok = ok and (both_inf or agree(req.closed_form, req.upper, BRACKET_RTOL, MU_SCALE))
    if np.isfinite(req.mu):
        method += "+nlp"
        ok = ok and sol_ok and agree(nlp_mu, req.mu, RTOL, MU_SCALE)
    return ok, details, method
