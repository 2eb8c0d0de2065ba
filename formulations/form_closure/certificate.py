"""Global certificate for one edge quadruple of general form closure: one bisection over all load points.

A unit force at point ``v`` is, with torques about ``v``, a semiclosure problem with the finger torques
``tau_i - c_vi`` (``c_vi = cross(v - G, d_i)``): a shear of wrench space, which leaves every determinant
``D_m`` unchanged and is affine in the torques (docs/theory.md §9).  On the cone of rays through the torque box
(``kappa lo <= tau <= kappa hi``, normalised by ``sum_m s D_m(tau) = 1``) the shifted torques are
``tau - kappa c_v``, still linear, so "``F_v <= t`` for every ``v``" is one intersection of second-order
cones ``||N_k (tau - kappa c_v)|| + r <= t * (s A tau)_l(k)``.  The SOCP ``max r`` at a trial ``t`` decides
the level for all load points at once: ``r* < 0`` proves ``t < F*``; ``r* >= 0`` gives a grip whose exact
value (numpy, :func:`value`) bounds ``F*`` above.  Flat grips lie outside the normalised cone; they do not
count for form closure (a force off G needs torque).  Clarabel is called directly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.semiclosure.certificate import linear_maps

#: ``r*`` below ``-R_TOL * t`` proves ``t < F*`` (rows are O(1) after normalising the torques).
R_TOL = 1e-7
#: Valid lower bounds of the value: a unit force needs ``sum x >= 1``, ``max x >= sum x / 4``.
T_LOWER = {"total": 1.0, "max": 0.25}
_STATUS = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate", "PrimalInfeasible": "infeasible",
           "AlmostPrimalInfeasible": "infeasible"}


def shifts(directions, center, points) -> np.ndarray:
    """``(V, 4)``: ``c_vi = cross(v - G, d_i)``, what finger i's torque about G loses about point ``v``."""
    d = np.asarray(directions, dtype=float)
    r = np.asarray(points, dtype=float).reshape(-1, 2) - np.asarray(center, dtype=float)
    return r[:, :1] * d[None, :, 1] - r[:, 1:] * d[None, :, 0]


def values(directions, torques, shift, orientation: int, objective: str = "total") -> np.ndarray:
    """``F_v`` per load point (the docs/theory.md §3 formula with torques about ``v``, through the linear maps of
    :func:`~optigrip.formulations.semiclosure.certificate.linear_maps`, vectorised over the points);
    ``inf`` outside closure."""
    return values_by_maps(*maps(directions, orientation, objective), torques, shift)


def values_by_maps(N, L, A, torques, shift) -> np.ndarray:
    """``F_v`` from the stacked numerator maps ``N`` (K, 2, 4), their determinant rows ``L`` and the signed
    determinant map ``A`` (orientation applied)."""
    tau = np.asarray(torques, dtype=float)
    den = A @ tau
    if np.min(den) <= 0:
        return np.full(np.atleast_2d(shift).shape[0], np.inf)
    rel = tau[None, :] - np.atleast_2d(shift)  # (V, 4)
    num = np.linalg.norm(np.einsum("kij,vj->vki", N, rel), axis=2)  # (V, K)
    return np.max(num / den[L][None, :], axis=1)


def value(directions, torques, shift, orientation: int, objective: str = "total") -> float:
    """``max_v F_v``: the grip's worst case over the load points."""
    return float(np.max(values(directions, torques, shift, orientation, objective)))


@dataclass(frozen=True)
class Program:
    """Clarabel's ``min c.x`` s.t. ``M x + s = b`` at ``t = 1``, ``x = (tau_1..4, kappa, r)``, ``M`` stored
    sparse; ``t_entries`` mark the entries ``-A_l`` of the cone tops (multiplied by ``t`` when solved)."""

    matrix: object  # scipy.sparse.csc_matrix
    t_entries: np.ndarray
    b: np.ndarray
    n_soc: int


def program(maps, lo, hi, shift) -> Program:
    """The rows of ``max r`` (module docstring) for the maps ``(N (K,2,4), L, s A)``, the torque box
    ``[lo, hi]`` and the shifts ``shift`` (same units)."""
    from scipy import sparse

    N, L, A = maps
    shift = np.atleast_2d(shift)
    head = np.zeros((10, 6))
    head[0, :4] = A.sum(axis=0)
    for i in range(4):  # tau_i - kappa lo_i >= 0, kappa hi_i - tau_i >= 0
        head[1 + 2 * i, i], head[1 + 2 * i, 4] = -1.0, lo[i]
        head[2 + 2 * i, i], head[2 + 2 * i, 4] = 1.0, -hi[i]
    head[9, 4] = -1.0
    K, V = len(L), shift.shape[0]
    cone = np.zeros((V, K, 3, 6))
    cone[:, :, 0, :4] = -A[L][None]
    cone[:, :, 0, 5] = 1.0
    cone[:, :, 1:, :4] = -N[None]
    cone[:, :, 1:, 4] = np.einsum("kij,vj->vki", N, shift)
    M = sparse.csc_array(np.vstack([head, cone.reshape(-1, 6)]))
    cols = np.repeat(np.arange(M.shape[1]), np.diff(M.indptr))  # column of every stored entry
    t_rows = 10 + 3 * np.arange(V * K)
    t_entries = np.flatnonzero(np.isin(M.indices, t_rows) & (cols < 4))
    b = np.zeros(M.shape[0])
    b[0] = 1.0
    return Program(M, t_entries, b, V * K)


@dataclass(frozen=True)
class Level:
    """The SOCP at one level: solver status, the slack ``r`` and the ray ``(tau, kappa)``."""

    status: str
    r: float
    tau: np.ndarray
    kappa: float


_P = None  # the zero quadratic term, built once (scipy is imported on first use)
_Q = np.r_[np.zeros(5), -1.0]


def solve_level(prog: Program, t: float) -> Level:
    """Clarabel on ``prog`` at level ``t`` (default tolerances)."""
    import clarabel

    global _P
    if _P is None:
        from scipy import sparse

        _P = sparse.csc_matrix((6, 6))
    M = prog.matrix.copy()
    M.data[prog.t_entries] *= t
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    cones = [clarabel.ZeroConeT(1), clarabel.NonnegativeConeT(9)] + [clarabel.SecondOrderConeT(3)] * prog.n_soc
    sol = clarabel.DefaultSolver(_P, _Q, M, prog.b, cones, settings).solve()
    status = _STATUS.get(str(sol.status), "failed")
    x = np.asarray(sol.x, dtype=float)
    if status in ("infeasible", "failed") or not np.all(np.isfinite(x)):
        return Level(status if status == "infeasible" else "failed", np.nan, np.full(4, np.nan), np.nan)
    return Level(status, float(x[5]), x[:4], float(x[4]))


def maps(directions, orientation: int, objective: str):
    """``(N (K, 2, 4), L (K,), s A (4, 4))``: the numerator and signed-determinant maps of the torques
    (``total`` in closed form here, tested against semiclosure's ``linear_maps``; ``max`` through it)."""
    if objective != "total":
        N, L, A = linear_maps(directions, objective)
        return np.array(N), np.asarray(L), orientation * A
    d = np.asarray(directions, dtype=float)
    N, A = np.zeros((4, 2, 4)), np.zeros((4, 4))
    for m in range(4):
        ia, ib, ic = (k for k in range(4) if k != m)
        u, w = d[ib] - d[ia], d[ic] - d[ia]  # xy of b - a and c - a; their torque rows are tau_b - tau_a, ...
        N[m, 0, [ia, ib, ic]] = [w[1] - u[1], -w[1], u[1]]
        N[m, 1, [ia, ib, ic]] = [u[0] - w[0], w[0], -u[0]]
        A[m, [ia, ib, ic]] = (-1) ** m * np.array([_cross2(d[ib], d[ic]), -_cross2(d[ia], d[ic]),
                                                   _cross2(d[ia], d[ib])])
    return N, np.arange(4), orientation * A


def _cross2(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


@dataclass(frozen=True)
class Certificate:
    """Bracket ``[lower, upper]`` of the best worst case of one quadruple and orientation; ``torques``
    (user's torque units) attain ``upper``; ``status`` converged | infeasible | stalled | proved (no grip
    of value at most ``beat``, decided by one SOCP)."""

    lower: float
    upper: float
    torques: np.ndarray | None
    steps: int
    status: str


def certify(directions, torque_lo, torque_hi, shift, orientation: int, objective: str = "total",
            beat: float | None = None, rtol: float = 1e-7, max_steps: int = 80) -> Certificate:
    """Bisection for ``min_tau max_v F_v`` over the torque box in closure orientation ``orientation``;
    with ``beat`` one SOCP first tries to prove that no grip has a value at most ``beat``."""
    lo, hi = np.minimum(torque_lo, torque_hi), np.maximum(torque_lo, torque_hi)
    shift = np.atleast_2d(np.asarray(shift, dtype=float))
    scale = max(float(np.abs(np.r_[lo, hi]).max()), float(np.abs(shift).max(initial=0.0)), 1e-300)
    N, L, A = maps(directions, orientation, objective)
    prog = program((N, L, A), lo / scale, hi / scale, shift / scale)
    first = T_LOWER[objective]
    if beat is not None and np.isfinite(beat) and beat > first:
        lev = solve_level(prog, float(beat))
        if lev.status == "infeasible" or (lev.status == "optimal" and lev.r < -R_TOL * beat):
            return Certificate(float(beat), np.inf, None, 1, "proved")

    def probe(trial: float) -> Probe:
        lev = solve_level(prog, trial)
        if lev.status not in ("optimal", "optimal_inaccurate"):
            return Probe(False, stop=True)
        if not lev.kappa > 0:
            return Probe(False)
        tau = lev.tau / lev.kappa * scale
        v = float(np.max(values_by_maps(N, L, A, tau, shift)))
        attained = lev.r >= -1e-9 * trial and v < trial * (1 + 1e-9)
        return Probe(attained, v if np.isfinite(v) else None, tau)

    br = bisect(probe, first, np.inf, sense="min", rtol=rtol, max_steps=max_steps)
    status = {"converged": "converged", "empty": "infeasible"}.get(br.status, "stalled")
    return Certificate(br.lower, br.upper, br.witness, br.steps, status)
