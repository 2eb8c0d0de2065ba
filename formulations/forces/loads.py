"""Contact forces for a load as linear programs (HiGHS), their duals as certificates, and the polar LP.

In the cone-edge variables ``α ≥ 0`` (one per primitive wrench ``ω_j = (d_j, λ cross(p − G, d_j))``,
``d_j = n ± μ t`` with unit normal part) the contact forces balance the load ``w`` when ``Σ α_j ω_j = −w``,
and contact ``c`` pushes with normal force ``Σ_{j∈c} α_j``.

- ``total``: ``min Σ α`` — dual ``max −w·u`` s.t. ``ω_j·u ≤ 1``: any such ``u`` bounds every balancing
  force system's total from below, and the optimum's ``u`` meets it (the certificate).
- ``max``: ``min t`` s.t. ``Σ_{j∈c} α_j ≤ t`` — dual ``max −w·u`` s.t. ``ω_j·u ≤ β_c`` (j ∈ c),
  ``Σ β = 1``, ``β ≥ 0``.
- No balancing forces: a direction ``u`` with ``ω_j·u ≤ 0`` for every wrench and ``−w·u > 0`` (Farkas):
  no force the contacts can push with has a positive component along ``u``, and the load asks for one.
- Polar: ``max s`` s.t. ``Σ α_j ω_j + s·w_u = 0``, every normal force ``≤ F``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.forces.lp import solve_lp

#: A dual certificate's residuals count as zero up to this, relative to the value's scale.
DUAL_TOL = 1e-7


@dataclass(frozen=True)
class ForceLP:
    """One load's LP answer: ``status`` ``optimal`` | ``infeasible`` | ``failed``; at an optimum the weights
    ``alpha``, the value, the dual direction ``u`` (and ``beta`` for ``max``), the dual's value and its
    worst constraint violation; when infeasible the separating ``u`` and its margins."""

    status: str
    alpha: np.ndarray | None = None
    value: float | None = None
    u: np.ndarray | None = None
    beta: np.ndarray | None = None
    dual_value: float | None = None
    dual_violation: float | None = None
    farkas_margin: float | None = None


def _farkas(W: np.ndarray, w: np.ndarray) -> ForceLP:
    m = len(W)
    res = solve_lp(w, W, np.full(m, -np.inf), np.zeros(m), -np.ones(3), np.ones(3))
    if res.status != "optimal" or res.value >= 0:
        return ForceLP("failed")
    u = res.x
    return ForceLP("infeasible", u=u, dual_value=float(-w @ u), dual_violation=float(max((W @ u).max(), 0.0)),
                   farkas_margin=float(-w @ u))


def force_lp(W: np.ndarray, owner: np.ndarray, w: np.ndarray, objective: str) -> ForceLP:
    """The contact-force LP of wrenches ``W`` (m×3, contact ``owner``) for the load ``w``, with its dual."""
    m, k = len(W), int(owner.max()) + 1
    if objective == "total":
        res = solve_lp(np.ones(m), W.T, -w, -w, np.zeros(m), np.full(m, np.inf))
        if res.status == "infeasible":
            return _farkas(W, w)
        if res.status != "optimal":
            return ForceLP("failed")
        u = res.y[:3]
        viol = float(max((W @ u - 1.0).max(), 0.0))
        return ForceLP("optimal", res.x, res.value, u, None, float(-w @ u), viol)
    A = np.zeros((3 + k, m + 1))
    A[:3, :m] = W.T
    A[3 + owner, np.arange(m)] = 1.0
    A[3:, m] = -1.0
    res = solve_lp(np.r_[np.zeros(m), 1.0], A, np.r_[-w, np.full(k, -np.inf)], np.r_[-w, np.zeros(k)],
                   np.r_[np.zeros(m), -np.inf], np.full(m + 1, np.inf))
    if res.status == "infeasible":
        return _farkas(W, w)
    if res.status != "optimal":
        return ForceLP("failed")
    u, beta = res.y[:3], -res.y[3:]
    viol = float(max((W @ u - beta[owner]).max(), abs(beta.sum() - 1.0), (-beta).max(), 0.0))
    return ForceLP("optimal", res.x[:m], float(res.x[m]), u, beta, float(-w @ u), viol)


def polar_lp(W: np.ndarray, owner: np.ndarray, wu: np.ndarray, limit: float) -> float | None:
    """The largest ``s`` with ``s·wu`` held and every normal force ``≤ limit`` (None if the LP fails)."""
    m, k = len(W), int(owner.max()) + 1
    A = np.zeros((3 + k, m + 1))
    A[:3, :m] = W.T
    A[:3, m] = wu
    A[3 + owner, np.arange(m)] = 1.0
    res = solve_lp(np.r_[np.zeros(m), -1.0], A, np.r_[np.zeros(3), np.full(k, -np.inf)],
                   np.r_[np.zeros(3), np.full(k, limit)], np.zeros(m + 1), np.full(m + 1, np.inf))
    return None if res.status != "optimal" else float(res.x[m])
