"""Global certificate for one edge quadruple: bisection on the quasiconvex game value (SPEC §3).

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
from functools import cache
from itertools import combinations

import numpy as np

from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.lazy import cvxpy as cp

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
    """The game value of the SPEC §3 formulas evaluated with numpy; ``inf`` outside closure."""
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
    problem: cp.Problem
    t: cp.Parameter
    N: tuple[cp.Parameter, ...]
    A: cp.Parameter
    lo: cp.Parameter
    hi: cp.Parameter
    tau: cp.Variable
    kappa: cp.Variable
    r: cp.Variable


@cache
def program(objective: str) -> _Program:
    """The DPP-parametrised SOCP of one objective, built once (cvxpy caches its canonicalisation)."""
    k = 4 if objective == "total" else 12
    L = [m for m in range(4)] if objective == "total" else [l for i, j in PAIRS for l in range(4)
                                                            if l not in (i, j)]
    t = cp.Parameter(nonneg=True, name="t")
    N = tuple(cp.Parameter((2, 4), name=f"N{q}") for q in range(k))
    A = cp.Parameter((4, 4), name="A")
    lo, hi = cp.Parameter(4, name="lo"), cp.Parameter(4, name="hi")
    tau, kappa, r, delta = cp.Variable(4), cp.Variable(nonneg=True), cp.Variable(), cp.Variable(4)
    cons = [delta == A @ tau, cp.sum(delta) == 1, tau >= kappa * lo, tau <= kappa * hi]
    cons += [cp.norm(N[q] @ tau) + r <= t * delta[L[q]] for q in range(k)]
    prob = cp.Problem(cp.Maximize(r), cons)
    assert prob.is_dpp()
    return _Program(prob, t, N, A, lo, hi, tau, kappa, r)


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
    """The objective's SOCP with this quadruple's maps and box set (torques rescaled to O(1))."""
    prog = program(objective)
    N, _, A = linear_maps(directions, objective)
    lo_box = np.minimum(torque_lo, torque_hi)
    hi_box = np.maximum(torque_lo, torque_hi)
    scale = max(float(np.abs(np.r_[lo_box, hi_box]).max()), 1e-300)
    prog.lo.value, prog.hi.value = lo_box / scale, hi_box / scale
    prog.A.value = orientation * A
    for par, mat in zip(prog.N, N):
        par.value = mat
    return prog, scale


#: ``r*`` below ``-R_TOL * t`` proves ``t < F*`` (the SOCP's rows are O(1) after normalising).
R_TOL = 1e-7


def exceeds(directions, torque_lo, torque_hi, orientation: int, objective: str, t: float) -> bool:
    """One SOCP of the bisection at ``t``: ``True`` proves that no strict-closure grip of the box in
    orientation ``orientation`` has ``F <= t``; ``False`` when it cannot be proven (a ray with ``r* >= 0``
    exists, or the solver did not finish).  Flat grips lie outside the normalised cone: price them apart."""
    prog, _ = _load(directions, torque_lo, torque_hi, orientation, objective)
    prog.t.value = float(t)
    prog.problem.solve(solver=cp.CLARABEL)
    if prog.problem.status == "infeasible":
        return True  # no ray of the box has sum s D = 1: no strict closure in this orientation
    if prog.problem.status != "optimal":
        return False
    return float(prog.r.value) < -R_TOL * float(t)


def certify(directions, torque_lo, torque_hi, orientation: int, objective: str = "total",
            rtol: float = 1e-7, max_steps: int = 80) -> Certificate:
    """Bisection for ``min F`` over torques in the box ``[torque_lo, torque_hi]`` in closure orientation
    ``orientation`` (torques in any consistent unit; ``F`` is scale-free)."""
    prog, scale = _load(directions, torque_lo, torque_hi, orientation, objective)
    # valid lower bounds: total >= |sum x d| = 1; max x >= total / 4
    first = 1.0 if objective == "total" else 0.25

    def probe(trial: float) -> Probe:
        prog.t.value = trial
        prog.problem.solve(solver=cp.CLARABEL)
        if prog.problem.status not in ("optimal", "optimal_inaccurate"):
            return Probe(False, stop=True)
        r = float(prog.r.value)
        tau = np.asarray(prog.tau.value, dtype=float)
        kappa = float(prog.kappa.value)
        value = game_value(directions, tau, orientation, objective) if kappa > 0 else np.inf
        # refuted when the slack is negative, or when r ~ 0 within the solver's tolerance but the witness
        # does not beat t (then t is the optimum there)
        attained = r >= -1e-9 * trial and value < trial * (1 + 1e-9)
        return Probe(attained, value if np.isfinite(value) else None, tau / kappa * scale if kappa > 0 else None)

    br = bisect(probe, first, np.inf, sense="min", rtol=rtol, max_steps=max_steps)
    status = {"converged": "converged", "empty": "infeasible"}.get(br.status, "stalled")
    return Certificate(br.lower, br.upper, br.witness, br.steps, status)
