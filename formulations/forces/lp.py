"""Linear programs through HiGHS (``highspy`` directly), with their duals: the closure LP of a wrench set
and its separating direction, and the contact-force LP of a load with its dual certificate.

HiGHS convention used throughout (checked by the tests on small LPs): for ``min cᵀx`` s.t.
``row_lo ≤ Ax ≤ row_hi``, ``col_lo ≤ x ≤ col_hi``, the row duals ``y`` satisfy ``c − Aᵀy = z`` (the
reduced costs), ``y ≥ 0`` on a row at its lower side and ``≤ 0`` at its upper side.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Primal and dual feasibility tolerances of every LP here (HiGHS's default is 1e-7; the certificates at
#: μ*(1 ± 1e-6) need the vertex solutions' own accuracy, about 1e-14 on these tiny LPs).
LP_TOL = 1e-10

_SOLVER = None


def _highs():
    """One quiet HiGHS instance of this package (its banner goes to the C-level stdout at creation)."""
    global _SOLVER
    if _SOLVER is None:
        from optigrip.models.closure import new_quiet_highs

        h = new_quiet_highs()
        h.setOptionValue("primal_feasibility_tolerance", LP_TOL)
        h.setOptionValue("dual_feasibility_tolerance", LP_TOL)
        _SOLVER = h
    return _SOLVER


@dataclass(frozen=True)
class LP:
    """An LP's outcome: ``status`` ``optimal`` | ``infeasible`` | ``unbounded`` | ``failed``; at an optimum
    the primal ``x``, the row duals ``y`` and the value."""

    status: str
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    value: float | None = None


def solve_lp(c, A, row_lo, row_hi, col_lo, col_hi) -> LP:
    """``min cᵀx`` s.t. ``row_lo ≤ A x ≤ row_hi``, ``col_lo ≤ x ≤ col_hi`` (``±inf`` for a free side)."""
    import highspy

    inf = highspy.kHighsInf
    A = np.asarray(A, dtype=float)
    m, n = A.shape

    def fin(v):
        return np.clip(np.asarray(v, dtype=float), -inf, inf)
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, m
    lp.col_cost_ = np.asarray(c, dtype=float)
    lp.col_lower_, lp.col_upper_ = fin(col_lo), fin(col_hi)
    lp.row_lower_, lp.row_upper_ = fin(row_lo), fin(row_hi)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
    lp.a_matrix_.start_ = np.arange(0, m * n + 1, n)
    lp.a_matrix_.index_ = np.tile(np.arange(n), m)
    lp.a_matrix_.value_ = A.ravel()
    h = _highs()
    h.clearSolver()
    h.passModel(lp)
    h.run()
    status = h.getModelStatus()
    S = highspy.HighsModelStatus
    if status == S.kOptimal:
        sol = h.getSolution()
        x = np.asarray(sol.col_value, dtype=float)
        return LP("optimal", x, np.asarray(sol.row_dual, dtype=float), float(np.dot(c, x)))
    if status == S.kInfeasible:
        return LP("infeasible")
    if status in (S.kUnbounded, S.kUnboundedOrInfeasible):
        return LP("unbounded" if status == S.kUnbounded else "failed")
    return LP("failed")


# --- closure ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Closure:
    """The closure LP of a wrench set: ``margin`` = max δ over ``Σα ω = 0, Σα = 1, α ≥ δ`` (> 0 with full
    rank: force closure), ``alpha`` its weights, ``direction`` a unit wrench direction ``u`` with
    ``u·ω ≥ 0`` for every wrench when the set does not close (from the LP dual, or a null direction of a
    rank-deficient set), and ``rank``."""

    closes: bool
    margin: float
    rank: int
    alpha: np.ndarray | None
    direction: np.ndarray | None


def unit_rows(W: np.ndarray) -> np.ndarray:
    return W / np.linalg.norm(W, axis=1, keepdims=True)


def wrench_rank(W: np.ndarray, rtol: float = 1e-9) -> tuple[int, np.ndarray]:
    """Numerical rank of the wrench rows and the weakest right singular direction."""
    _, s, vt = np.linalg.svd(W, full_matrices=True)
    return int(np.sum(s > rtol * s[0])), vt[-1]


def closure(W: np.ndarray, tol: float = 1e-12) -> Closure:
    """Whether the wrenches ``W`` (m×3) positively span the wrench space (force closure), exactly: the LP
    above on unit rows (so δ does not depend on the wrenches' lengths) and the rank."""
    U = unit_rows(np.asarray(W, dtype=float))
    m = len(U)
    rank, null = wrench_rank(U)
    # variables (α_1 … α_m, δ), α free; rows: Uᵀα = 0 (3), Σα ≤ 1, α_j − δ ≥ 0 (m).  α = 0, δ = 0 is
    # feasible and mδ ≤ Σα ≤ 1, so the LP always has an optimum δ* ≥ 0, > 0 iff a strictly positive
    # combination vanishes; at δ* = 0 its dual (min ν s.t. ω_j·y ≤ ν, Σ_j (ν − ω_j·y) = 1, ν ≥ 0) has
    # ν = 0, so −y has ω_j·(−y) ≥ 0 for every wrench, with sum 1.
    A = np.zeros((4 + m, m + 1))
    A[:3, :m] = U.T
    A[3, :m] = 1.0
    A[4:, :m] = np.eye(m)
    A[4:, m] = -1.0
    lo = np.r_[np.zeros(3), -np.inf, np.zeros(m)]
    hi = np.r_[np.zeros(3), 1.0, np.full(m, np.inf)]
    res = solve_lp(np.r_[np.zeros(m), -1.0], A, lo, hi, np.full(m + 1, -np.inf), np.full(m + 1, np.inf))
    if res.status != "optimal":
        raise RuntimeError(f"the closure LP did not solve ({res.status}); it always has an optimum")
    delta = float(res.x[m])
    alpha = res.x[:m]
    if rank < 3:
        u = null if np.sum(U @ null) >= 0 else -null
        return Closure(False, delta, rank, alpha, u)
    if delta > tol:
        return Closure(True, delta, rank, alpha, None)
    u = -res.y[:3]  # the equality rows' duals (see above)
    u = u / (np.linalg.norm(u) or 1.0)
    return Closure(False, delta, rank, alpha, u)
