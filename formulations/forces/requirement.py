"""The least friction coefficient that closes fixed contacts: exact closure tests, bisection, Nguyen's
closed form for two contacts, and the certificate (docs/theory.md §7).

**Finite or not.**  Over all finite μ the cones of the contacts taking μ sweep their open half-planes
``{f : f·n > 0}``; closure at some finite μ is an open condition, so it holds iff the *limit generators*
``n, t, −t`` (and the fixed contacts' own cone edges) close (:meth:`Contacts.limit_generators`).  When
they do not, the closure LP's dual gives a wrench direction no finite μ can resist: μ* = ∞.

**Bisection.**  Closure is monotone in μ (cones only grow), so bisection on the exact closure test of
:func:`optigrip.formulations.forces.lp.closure` brackets μ*; its upper end starts from the internal
force the limit generators' LP returns (``μ = max |f_t| / f_n`` over the loaded contacts closes).

**Two contacts** (Nguyen 1988): closure iff the line ``p1p2`` lies strictly inside both double cones with
one sense (squeezing, or pushing apart across a notch), so ``μ* = tan max(θ1, θ2)``, ``θ_i`` the angle
between the inward normal at ``p_i`` and the line (∞ when either angle reaches π/2, or a contact at its
own μ does not contain it, or a contact is frictionless: three wrenches cannot close).

**Certificate.**  Closure at μ*(1 + 1e-6) (the LP's positive weights, checked by a residual) and a
separating direction at μ*(1 − 1e-6) (checked: ``u·ω ≥ 0`` for every unit wrench); at μ* ≤ 1e-7 (zero up
to round-off) there is nothing below to separate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.forces.contacts import Contacts
from optigrip.formulations.forces.lp import closure, unit_rows

#: The certificate's relative offsets around μ*.
CERT_STEP = 1e-6
#: Bisection stops at this relative width of the bracket (below the certificate's step).
BISECT_RTOL = 1e-10
#: A certificate's residuals count as zero up to this (unit wrenches, weights summing to ≤ 1).
CERT_TOL = 1e-9
#: Bisection stops below this μ (a grasp that closes for every μ > 0, up to round-off, reports μ* ≤ this).
MU_FLOOR = 1e-12
#: Below this μ* the separation at μ*(1 − 1e-6) is not certified: the cone edges then differ by less than
#: the round-off of the wrenches' dot products (μ* is zero up to round-off of the placement).
MU_ROUNDOFF = 1e-7
#: μ beyond this is treated as the limit (tan 89.99999°); a grasp that needs more is reported as needing it.
MU_CAP = 1e7


def lam_of(contacts: Contacts) -> float:
    """The λ the closure LPs use: 1/scale of the grasp (closure does not depend on it; conditioning does)."""
    return 1.0 / contacts.scale()


def closes(contacts: Contacts, mu: float):
    """The exact closure test at friction ``mu`` (:class:`~.lp.Closure`)."""
    W, _ = contacts.primitive(mu, lam_of(contacts))
    return closure(W)


def nguyen(contacts: Contacts) -> float:
    """Two contacts: μ* in closed form (``inf`` when no μ closes them).

    The line p1p2 must lie inside both double cones with one sense: the fingers squeeze along it
    (``p2 − p1`` inside the cone at ``p1``) or, across a notch of a concave part, push apart
    (``p1 − p2`` inside it); either way the two forces along the line cancel."""
    if contacts.k != 2:
        raise ValueError("Nguyen's closed form is for two contacts")
    v = contacts.points[1] - contacts.points[0]
    if np.linalg.norm(v) <= 1e-12 * contacts.scale():
        return float("inf")
    best = float("inf")
    for sense in (1.0, -1.0):
        need, ok = [], True
        for c, d in ((0, sense * v), (1, -sense * v)):
            n, t = contacts.normals[c], contacts.tangents[c]
            dn, dt = float(np.dot(d, n)), abs(float(np.dot(d, t)))
            if dn <= 0:
                ok = False
                break
            tan, own = dt / dn, contacts.friction[c]
            if own is None:
                need.append(tan)
            elif not tan < own:
                ok = False
                break
        if ok:
            best = min(best, max(need) if need else 0.0)
    return best


@dataclass(frozen=True)
class Requirement:
    """μ* of fixed contacts and how it was found: the bisection bracket ``[lower, upper]`` (``upper`` =
    ``inf`` when no μ closes), the closed form (two contacts), bisection steps, and the certificate."""

    mu: float
    lower: float
    upper: float
    closed_form: float | None
    steps: int
    certificate: dict


def _limit(contacts: Contacts):
    return closure(contacts.limit_generators(lam_of(contacts)))


def _start_upper(contacts: Contacts, lim) -> float:
    """A μ that closes: the largest |f_t|/f_n of the limit LP's internal force (strictly positive weights)."""
    G = contacts.limit_generators(lam_of(contacts))
    a = lim.alpha / np.linalg.norm(G, axis=1)  # weights of the raw generators
    worst, row = 0.0, 0
    for c, f in enumerate(contacts.friction):
        if f is None:
            fn, ft = a[row], a[row + 1] - a[row + 2]
            worst = max(worst, abs(ft) / fn)
            row += 3
        else:
            row += 2 if f > 0 else 1
    return max(worst * 2.0, 1e-6)


def bisect(contacts: Contacts, rtol: float = BISECT_RTOL) -> tuple[float, float, int]:
    """``(lower, upper, steps)``: closure fails at ``lower`` and holds at ``upper`` (``lower = 0`` when μ = 0
    closes, then ``upper = 0``); ``upper = inf`` when no finite μ closes."""
    if closes(contacts, 0.0).closes:
        return 0.0, 0.0, 1
    lim = _limit(contacts)
    if not lim.closes:
        return float("inf"), float("inf"), 1
    lo, hi, steps = 0.0, _start_upper(contacts, lim), 1
    while not closes(contacts, hi).closes:  # the start closes in exact arithmetic; keep safe
        lo, hi, steps = hi, 2 * hi, steps + 1
        if hi > MU_CAP:
            return lo, float("inf"), steps
    while hi - lo > rtol * hi and hi > MU_FLOOR:
        mid = 0.5 * (lo + hi)
        steps += 1
        if closes(contacts, mid).closes:
            hi = mid
        else:
            lo = mid
    return lo, hi, steps


def certificate(contacts: Contacts, mu: float) -> dict:
    """Closure at ``mu (1 + CERT_STEP)`` and separation at ``mu (1 − CERT_STEP)``, each checked by numpy
    on the LP's own output (weights and residual; direction and the smallest ``u·ω``)."""
    lam = lam_of(contacts)
    out: dict = {"step": CERT_STEP}
    if not np.isfinite(mu):
        lim = closure(contacts.limit_generators(lam))
        u = lim.direction
        G = unit_rows(contacts.limit_generators(lam))
        worst = float((G @ u).min()) if u is not None else None
        out["below"] = {"mu": None, "direction": u, "min_dot": worst,
                        "holds": bool(u is not None and worst >= -CERT_TOL),
                        "meaning": "no finite μ closes: every wrench of every finite cone has u·ω ≥ 0"}
        out["above"] = None
        out["holds"] = out["below"]["holds"]
        return out
    # at μ* ≤ MU_ROUNDOFF the cone edges are too close to tell apart: certify closure at MU_ROUNDOFF instead
    up = mu * (1 + CERT_STEP) if mu > MU_ROUNDOFF else (MU_ROUNDOFF if mu > 0 else 0.0)
    W, _ = contacts.primitive(up, lam)
    c = closure(W)
    U = unit_rows(W)
    resid = float(np.abs(U.T @ c.alpha).max()) if c.alpha is not None else None
    above_ok = bool(c.closes and c.rank == 3 and c.alpha.min() > 0 and resid <= CERT_TOL)
    out["above"] = {"mu": up, "closes": c.closes, "margin": c.margin, "min_weight": float(c.alpha.min()),
                    "residual": resid, "rank": c.rank, "holds": above_ok}
    if mu > MU_ROUNDOFF:
        dn = mu * (1 - CERT_STEP)
        W, _ = contacts.primitive(dn, lam)
        s = closure(W)
        ok = s.direction is not None
        worst = float((unit_rows(W) @ s.direction).min()) if ok else None
        out["below"] = {"mu": dn, "closes": s.closes, "direction": s.direction, "min_dot": worst,
                        "holds": bool(ok and not s.closes and worst >= -CERT_TOL),
                        "meaning": "u·ω ≥ 0 for every primitive wrench: the grasp cannot resist a wrench along −u"}
    else:
        out["below"] = None
        out["below_omitted"] = f"μ* ≤ {MU_ROUNDOFF:g}: zero up to round-off, nothing below it to separate"
    out["holds"] = bool(above_ok and (out["below"] is None or out["below"]["holds"]))
    return out


def requirement(contacts: Contacts) -> Requirement:
    """μ* of fixed contacts: bisection, closed form (two contacts: the value), certificate at μ*."""
    lo, hi, steps = bisect(contacts)
    closed = nguyen(contacts) if contacts.k == 2 else None
    # two contacts: the closed form is exact (the bisection, beside it, resolves μ only to ~1e-9 near 0)
    mu = closed if closed is not None and np.isfinite(closed) and np.isfinite(hi) else hi
    return Requirement(mu, lo, hi, closed, steps, certificate(contacts, mu))
