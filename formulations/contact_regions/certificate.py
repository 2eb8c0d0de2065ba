"""The SOCP certificates of contact regions for four primitive wrenches on fixed edges (docs/theory.md §5), in
Clarabel's own form (numpy cone data, no modelling layer).

With ``n_m``, ``D_m`` affine in the fractions (:mod:`.faces`) and one closure orientation ``s``, "ε ≥ t at
fractions ``a``" is four second-order cones ``t·‖n_m(a)‖ ≤ s·D_m(a)``.  By the corner theorem every
point of the box ``[a, b]`` has ε ≥ t exactly when both corners do, and the box's diagonal keeps closure
all the way, so both corners share the orientation.  Hence, per orientation:

- the best ε of the edges: bisection on ``t`` over the feasibility SOCP (``max r`` with slack ``r``);
- the longest regions at level ``t``: ``max ℓ`` (``min_length``: ``b = a + ℓ/L``) or ``max Σ L_c (b_c −
  a_c)`` (``sum_length``) subject to the cones at ``a`` and at ``b`` — one SOCP, global.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.contact_regions.faces import AffineFaces

_STATUS = {"Solved": "optimal", "AlmostSolved": "optimal", "PrimalInfeasible": "infeasible",
           "AlmostPrimalInfeasible": "infeasible"}


@dataclass(frozen=True)
class Conic:
    """One solve: status (``optimal`` / ``infeasible`` / ``failed``) and the primal point."""

    status: str
    x: np.ndarray | None


def _solve(faces: AffineFaces, s: int, t: float, corners, q, G, h, slack: int | None = None) -> Conic:
    """``min q·x`` s.t. ``G x ≤ h`` and, for every corner map ``a' = C x + c`` and face m,
    ``t‖n_m(a')‖ (+ x[slack]) ≤ s D_m(a')``."""
    import clarabel
    from scipy import sparse

    n = len(q)
    A_rows, b_rows = [np.asarray(G, float)], [np.asarray(h, float)]
    cones = [clarabel.NonnegativeConeT(len(h))]
    for C, c in corners:
        for m in range(4):
            top = -s * faces.D1[m] @ C
            if slack is not None:
                top = top + np.eye(n)[slack]
            A_rows += [top[None], -t * faces.N1[m] @ C]
            b_rows += [np.array([s * (faces.D0[m] + faces.D1[m] @ c)]), t * (faces.N0[m] + faces.N1[m] @ c)]
            cones.append(clarabel.SecondOrderConeT(4))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), np.asarray(q, float),
                                 sparse.csc_matrix(np.vstack(A_rows)), np.concatenate(b_rows), cones,
                                 settings).solve()
    status = _STATUS.get(str(sol.status), "failed")
    x = np.asarray(sol.x, dtype=float)
    if status != "optimal" or not np.all(np.isfinite(x)):
        return Conic(status, None)
    return Conic(status, x)


def _box_rows(k: int, lo, hi, extra: int):
    """``lo ≤ a ≤ hi`` for ``x = (a, extra entries)``."""
    eye = np.hstack([np.eye(k), np.zeros((k, extra))])
    return np.vstack([-eye, eye]), np.r_[-np.asarray(lo, float), np.asarray(hi, float)]


def largest_slack(faces: AffineFaces, s: int, t: float, lo, hi, shifts=None) -> tuple[np.ndarray, float] | None:
    """``max r ≤ 1`` over fractions ``x`` in ``[lo, hi]`` s.t. ``t‖n_m(x + d)‖ + r ≤ s·D_m(x + d)`` for every
    shift ``d`` in ``shifts`` (default: the point itself) and face m; ``(x, r)`` or None (solver failed).
    With shifts ``±h`` it scores both corners of the box ``x ± h`` at once."""
    k = len(lo)
    G, h = _box_rows(k, lo, hi, 1)
    G = np.vstack([G, np.r_[np.zeros(k), 1.0]])  # r ≤ 1
    h = np.r_[h, 1.0]
    C = np.hstack([np.eye(k), np.zeros((k, 1))])
    shifts = [np.zeros(k)] if shifts is None else [np.asarray(d, float) for d in shifts]
    sol = _solve(faces, s, t, [(C, d) for d in shifts], np.r_[np.zeros(k), -1.0], G, h, slack=k)
    if sol.x is None:
        return None
    return np.clip(sol.x[:k], lo, hi), float(sol.x[k])


def level_feasible(faces: AffineFaces, s: int, t: float, lo, hi) -> np.ndarray | None:
    """Fractions with ε ≥ t in orientation ``s`` (strictly inside closure at ``t = 0``), or None."""
    out = largest_slack(faces, s, t, lo, hi)
    if out is None or out[1] < (1e-9 if t == 0.0 else 0.0):
        return None
    return out[0]


@dataclass(frozen=True)
class Optimum:
    """The best ε of the edges: ``lower ≤ max ε ≤ upper``, its orientation and a witness (None: no closure)."""

    lower: float | None
    upper: float | None
    orientation: int | None
    witness: np.ndarray | None
    steps: int


def best_epsilon(faces: AffineFaces, lo, hi, t_max: float, tol: float = 1e-9) -> Optimum:
    """Bisection on t over :func:`level_feasible`, both orientations."""
    best, steps = Optimum(None, None, None, None, 0), 0
    for s in (1, -1):
        steps += 1
        if level_feasible(faces, s, 0.0, lo, hi) is None:
            continue

        def probe(t: float, s=s) -> Probe:
            x = level_feasible(faces, s, t, lo, hi)
            return Probe(x is not None, witness=x)

        br = bisect(probe, 0.0, t_max, sense="max", atol=tol * t_max, rtol=0.0)
        steps += br.steps
        if best.lower is None or br.lower > best.lower:
            wit = br.witness if br.witness is not None else level_feasible(faces, s, 0.0, lo, hi)
            best = Optimum(br.lower, br.upper if best.upper is None else max(best.upper, br.upper), s, wit, 0)
        elif best.upper is not None:
            best = Optimum(best.lower, max(best.upper, br.upper), best.orientation, best.witness, 0)
    return Optimum(best.lower, best.upper, best.orientation, best.witness, steps)


@dataclass(frozen=True)
class Regions:
    """The longest regions at level t: their value (ℓ, or the sum of lengths), ends ``a``, ``b``, orientation."""

    value: float
    lo: np.ndarray
    hi: np.ndarray
    orientation: int


def longest_regions(faces: AffineFaces, lengths, lo, hi, t: float, objective: str,
                    moving=None) -> Regions | None:
    """``max ℓ`` (``min_length``) or ``max Σ`` (``sum_length``) over both orientations; None: no box at level t.
    ``moving`` (``min_length`` only): which contacts get a region (the others stay a point in ``[lo, hi]``)."""
    L = np.asarray(lengths, float)
    k, scale = len(L), float(L.max())
    moves = np.ones(k, bool) if moving is None else np.asarray(moving, bool)
    best = None
    for s in (1, -1):
        if objective == "min_length":  # x = (a, u), ℓ = u·scale, b = a + u·scale/L
            step = np.where(moves, scale / L, 0.0)
            G, h = _box_rows(k, lo, hi, 1)
            G[k:, k] = step  # a + u·step ≤ hi
            G = np.vstack([G, np.r_[np.zeros(k), -1.0]])
            h = np.r_[h, 0.0]
            corners = [(np.hstack([np.eye(k), np.zeros((k, 1))]), np.zeros(k)),
                       (np.hstack([np.eye(k), step[:, None]]), np.zeros(k))]
            sol = _solve(faces, s, t, corners, np.r_[np.zeros(k), -1.0], G, h)
            if sol.x is None:
                continue
            u = max(float(sol.x[k]), 0.0)
            a = sol.x[:k]
            found = Regions(u * scale, a, a + u * step, s)
        else:  # x = (a, b)
            I, Z = np.eye(k), np.zeros((k, k))
            G = np.vstack([np.hstack([-I, Z]), np.hstack([Z, I]), np.hstack([I, -I])])
            h = np.r_[-np.asarray(lo, float), np.asarray(hi, float), np.zeros(k)]
            corners = [(np.hstack([I, Z]), np.zeros(k)), (np.hstack([Z, I]), np.zeros(k))]
            sol = _solve(faces, s, t, corners, np.r_[L, -L] / scale, G, h)
            if sol.x is None:
                continue
            a, b = sol.x[:k], np.maximum(sol.x[k:], sol.x[:k])
            found = Regions(float(L @ (b - a)), a, b, s)
        if best is None or found.value > best.value:
            best = found
    return best
