"""Global certificate for one edge quadruple: bisection on the quasiconvex game value (docs/theory.md §3).

With the edges fixed every face normal ``(n_m)_xy`` (L1), every pair cross product ``(w_i x w_j)_xy``
(L-infinity) and every determinant ``D_m`` is *linear* in the torque vector ``tau``, so ``F(tau) <= t``
is a set of second-order cones ``||N_k tau|| <= t * s D_l(k)(tau)``.  ``F`` is scale-free, so we work on
the cone of rays through the torque box (``kappa * lo <= tau <= kappa * hi``, ``kappa >= 0``) and
normalise by ``sum_m s D_m = 1``, which excludes the degenerate all-zero torque.  For a trial ``t`` the
SOCP ``max r`` s.t. ``||N_k tau|| + r <= t * delta_l``, ``delta = s A tau`` is always feasible and
bounded; ``r* < 0`` proves ``t < F*`` and ``r* >= 0`` gives a grip whose exact value bounds ``F*`` above.
The linear maps are computed here with numpy, independently of the CasADi NLP.
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from optigrip.formulations.bisection import Probe, bisect

PAIRS = tuple(combinations(range(4), 2))


def _wrenches(directions, torques) -> list[np.ndarray]:
    return [np.array([d[0], d[1], t], dtype=float) for d, t in zip(directions, torques)]


def signed_det(w, m: int) -> float:
    """``(-1)^m det`` of the three wrenches other than ``m``, in order (numpy)."""
    others = [w[k] for k in range(4) if k != m]
    return (-1) ** m * float(np.linalg.det(np.column_stack(others)))


def face_normal_xy(w, m: int) -> np.ndarray:
    a, b, c = (w[k] for k in range(4) if k != m)
    return np.cross(b - a, c - a)[:2]


def _numerators(w, objective: str) -> list[tuple[np.ndarray, int]]:
    """``(vector whose norm is the numerator, index l of the determinant in the denominator)``."""
    if objective == "total":
        return [(face_normal_xy(w, m), m) for m in range(4)]
    out = []
    for i, j in PAIRS:
        c = np.cross(w[i], w[j])[:2]
        out.extend((c, l) for l in range(4) if l not in (i, j))
    return out


def game_value(directions, torques, orientation: int, objective: str = "total") -> float:
    """The game value of the docs/theory.md §3 formulas evaluated with numpy; ``inf`` outside closure."""
    w = _wrenches(directions, torques)
    dens = [orientation * signed_det(w, m) for m in range(4)]
    if min(dens) <= 0:
        return np.inf
    return max(float(np.linalg.norm(v)) / dens[l] for v, l in _numerators(w, objective))


def linear_maps(directions, objective: str):
    """``(N, L, A)``: numerator matrices ``N_k`` (2x4), their determinant index ``l(k)`` and ``A`` with
    ``(-1)^m det_m = A[m] @ tau``, read off by evaluating at the unit torque vectors (all maps are linear
    in ``tau``)."""
    basis = np.eye(4)
    per_basis = [_numerators(_wrenches(directions, e), objective) for e in basis]
    N = [np.column_stack([per_basis[q][k][0] for q in range(4)]) for k in range(len(per_basis[0]))]
    L = [l for _, l in per_basis[0]]
    A = np.array([[signed_det(_wrenches(directions, e), m) for e in basis] for m in range(4)])
    return N, L, A


@dataclass(frozen=True)
class _Program:
    """The SOCP of one quadruple and orientation in Clarabel's form ``min c.x`` s.t. ``A x + s = b``,
    ``s`` in (zero 1, nonnegative 9, second-order 3 x k), ``x = (tau_1..tau_4, kappa, r)``; the rows whose
    entries scale with ``t`` are ``t_rows`` (their ``tau`` columns hold ``-A[l(q)]``, multiplied by ``t``
    when solved).  Built with numpy and ``scipy.sparse``; no modelling layer."""

    base: np.ndarray  # (rows, 6) constraint matrix at t = 1
    t_rows: np.ndarray  # row indices of the cone tops t * delta_l - r
    b: np.ndarray
    cones: tuple


def _program(N, L, A, lo, hi) -> _Program:
    """The rows of ``max r`` s.t. ``sum(A tau) = 1``, ``kappa lo <= tau <= kappa hi``, ``kappa >= 0`` and
    ``||N_q tau|| + r <= t (A tau)_l(q)`` (module docstring)."""
    import clarabel

    rows = [np.r_[A.sum(axis=0), 0.0, 0.0]]  # zero cone: sum delta = 1
    for i in range(4):  # nonnegative: tau_i - kappa lo_i >= 0, kappa hi_i - tau_i >= 0
        e = np.eye(4)[i]
        rows.append(np.r_[-e, lo[i], 0.0])
        rows.append(np.r_[e, -hi[i], 0.0])
    rows.append(np.r_[np.zeros(4), -1.0, 0.0])  # kappa >= 0
    t_rows = []
    for Nq, l in zip(N, L):  # s = (t A_l tau - r, N_q tau) in the second-order cone
        t_rows.append(len(rows))
        rows.append(np.r_[-A[l], 0.0, 1.0])
        rows.extend(np.c_[-Nq, np.zeros((2, 2))])
    base = np.array(rows)
    b = np.zeros(len(rows))
    b[0] = 1.0
    cones = (clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(9)) + tuple(clarabel.SecondOrderConeT(3) for _ in N)
    return _Program(base, np.array(t_rows), b, cones)


@dataclass(frozen=True)
class _Solved:
    status: str  # optimal | optimal_inaccurate | infeasible | failed
    r: float
    tau: np.ndarray
    kappa: float


_STATUS = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate", "PrimalInfeasible": "infeasible",
           "AlmostPrimalInfeasible": "infeasible"}


def _solve(prog: _Program, t: float) -> _Solved:
    """Clarabel on the program at ``t`` (its default tolerances, as cvxpy would call it)."""
    import clarabel
    from scipy import sparse

    M = prog.base.copy()
    M[prog.t_rows, :4] *= t
    P = sparse.csc_matrix((6, 6))
    q = np.r_[np.zeros(5), -1.0]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = clarabel.DefaultSolver(P, q, sparse.csc_matrix(M), prog.b, list(prog.cones), settings).solve()
    status = _STATUS.get(str(sol.status), "failed")
    x = np.asarray(sol.x, dtype=float)
    if status in ("infeasible", "failed") or not np.all(np.isfinite(x)):
        return _Solved(status if status == "infeasible" else "failed", np.nan, np.full(4, np.nan), np.nan)
    return _Solved(status, float(x[5]), x[:4], float(x[4]))


@dataclass(frozen=True)
class Certificate:
    """Bracket ``[lower, upper]`` of the optimum for one quadruple and orientation, and the grip
    (torques) achieving ``upper``."""

    lower: float
    upper: float
    torques: np.ndarray | None
    steps: int
    status: str  # converged | infeasible | stalled

    @property
    def value(self) -> float:
        return self.upper


def _load(directions, torque_lo, torque_hi, orientation: int, objective: str) -> tuple[_Program, float]:
    """The objective's SOCP with this quadruple's maps and box (torques rescaled to O(1)), and the scale."""
    N, L, A = linear_maps(directions, objective)
    lo_box = np.minimum(torque_lo, torque_hi)
    hi_box = np.maximum(torque_lo, torque_hi)
    scale = max(float(np.abs(np.r_[lo_box, hi_box]).max()), 1e-300)
    return _program(N, L, orientation * A, lo_box / scale, hi_box / scale), scale


#: ``r*`` below ``-R_TOL * t`` proves ``t < F*`` (the SOCP's rows are O(1) after normalising).
R_TOL = 1e-7


def exceeds(directions, torque_lo, torque_hi, orientation: int, objective: str, t: float) -> bool:
    """One SOCP of the bisection at ``t``: ``True`` proves that no strict-closure grip of the box in
    orientation ``orientation`` has ``F <= t``; ``False`` when it cannot be proven (a ray with ``r* >= 0``
    exists, or the solver did not finish).  Flat grips lie outside the normalised cone: price them apart."""
    prog, _ = _load(directions, torque_lo, torque_hi, orientation, objective)
    sol = _solve(prog, float(t))
    if sol.status == "infeasible":
        return True  # no ray of the box has sum s D = 1: no strict closure in this orientation
    if sol.status != "optimal":
        return False
    return sol.r < -R_TOL * float(t)


def certify(directions, torque_lo, torque_hi, orientation: int, objective: str = "total",
            rtol: float = 1e-7, max_steps: int = 80) -> Certificate:
    """Bisection for ``min F`` over torques in the box ``[torque_lo, torque_hi]`` in closure orientation
    ``orientation`` (torques in any consistent unit; ``F`` is scale-free)."""
    prog, scale = _load(directions, torque_lo, torque_hi, orientation, objective)
    # valid lower bounds: total >= |sum x d| = 1; max x >= total / 4
    first = 1.0 if objective == "total" else 0.25

    def probe(trial: float) -> Probe:
        sol = _solve(prog, trial)
        if sol.status not in ("optimal", "optimal_inaccurate"):
            return Probe(False, stop=True)
        r, tau, kappa = sol.r, sol.tau, sol.kappa
        value = game_value(directions, tau, orientation, objective) if kappa > 0 else np.inf
        # refuted when the slack is negative, or when r ~ 0 within the solver's tolerance but the witness
        # does not beat t (then t is the optimum there)
        attained = r >= -1e-9 * trial and value < trial * (1 + 1e-9)
        return Probe(attained, value if np.isfinite(value) else None, tau / kappa * scale if kappa > 0 else None)

    br = bisect(probe, first, np.inf, sense="min", rtol=rtol, max_steps=max_steps)
    status = {"converged": "converged", "empty": "infeasible"}.get(br.status, "stalled")
    return Certificate(br.lower, br.upper, br.witness, br.steps, status)
