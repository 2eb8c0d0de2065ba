"""A certified bracket of the robust optimum for more than four primitive wrenches (3–4 frictional
contacts, 6–8 wrenches; docs/theory.md §5), by branch and bound over boxes of finger *centres*.

The robust value of centres ``x`` is ``r(x) = min(ε(x − h), ε(x + h))`` (the corner theorem; ``h = δ/L``
per finger, in fractions).  For a box ``C = [c_lo, c_hi]`` of centres:

- **lower bound**: ``r`` at the box's middle, exact (two ε evaluations) — a grip that attains it;
- **upper bound**: every ``x ∈ C`` has ``r(x) ≤ ε(x − h) ≤ max over C − h of ε`` and likewise for
  ``C + h``, so ``min(U(C − h), U(C + h))`` bounds ``r`` on ``C``, where ``U`` is friction-grasp's
  rigorous box bound of ε (:func:`optigrip.formulations.friction.bnb.evaluate`: the exact maximum of the
  support function over the box at the candidate normals, and the second-order bound once a level is
  known).  As ``C`` shrinks to a point both bounds tend to ``r`` there, so the bracket closes.

Boxes whose bound is at most the incumbent (times ``1 + rtol``) are discarded; the largest bound of the
discarded and open boxes bounds every centre: that is the certificate.  The incumbent is finally polished
by a local search on the exact ``r`` (it only raises the attained lower end).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.friction import bnb
from optigrip.formulations.friction.geometry import Grip, epsilon_batch

#: Rounds after which the incumbent is polished by a local search (and once more at the end).
POLISH_ROUNDS = (8, 24)


@dataclass(frozen=True)
class RobustBracket:
    """``lower ≤ max_x r(x) ≤ upper``; ``centre`` attains ``lower``; ``nodes`` evaluated; ``status``:
    ``converged`` (gap within ``rtol``), ``budget`` (nodes or rounds spent) or ``infeasible``."""

    lower: float | None
    upper: float | None
    centre: np.ndarray | None
    nodes: int
    status: str


def robust_value(grip: Grip, x, h) -> float:
    """``r(x)``: the exact worst ε of the box ``x ± h`` (0 when either corner loses closure)."""
    x = np.asarray(x, float)
    W = np.stack([grip.wrenches(x - h), grip.wrenches(x + h)])
    return float(max(0.0, epsilon_batch(W, "l1", grip.per).min()))


def _bounds(batch, lo, hi, h, level):
    """(lower, upper) of ``r`` on the centre boxes ``[lo, hi]`` (rows)."""
    cid = np.zeros(len(lo), int)
    lb1, ub1 = bnb.evaluate(batch, cid, lo - h, hi - h, level)
    lb2, ub2 = bnb.evaluate(batch, cid, lo + h, hi + h, level)
    lb = np.maximum(np.minimum(lb1, lb2), 0.0)
    return lb, np.maximum(np.minimum(ub1, ub2), lb)


def robust_bracket(poly, center, edges, mu: float, torque_weight: float, grip: Grip, h, rtol: float = 1e-6,
                   max_nodes: int = 400_000, max_rounds: int = 200) -> RobustBracket:
    """Branch and bound (module docstring) on fixed ``edges``; ``grip`` their contacts, ``h`` the half-widths."""
    lo0, hi0 = grip.lo + h, grip.hi - h
    if np.any(lo0 > hi0):
        return RobustBracket(None, None, None, 0, "infeasible")
    batch = bnb.make_batch(poly, center, np.asarray([edges]), grip.lo[None], grip.hi[None], mu, torque_weight, "l1")
    lo, hi = lo0[None].copy(), hi0[None].copy()
    lb, ub = _bounds(batch, lo, hi, h, None)
    best, at, closed, nodes = float(lb[0]), 0.5 * (lo[0] + hi[0]), 0.0, 1
    scale = np.array([poly.edge_length(e) for e in edges])
    for r in range(max_rounds):
        thr = best * (1 + rtol) if best > 0 else 0.0
        keep = ub > thr
        closed = max(closed, float(ub[~keep].max(initial=0.0)))
        lo, hi, ub = lo[keep], hi[keep], ub[keep]
        if not len(lo) or nodes >= max_nodes:
            break
        rows = np.arange(len(lo))
        dim = np.argmax((hi - lo) * scale, axis=1)
        mid = 0.5 * (lo[rows, dim] + hi[rows, dim])
        hi1, lo2 = hi.copy(), lo.copy()
        hi1[rows, dim], lo2[rows, dim] = mid, mid
        lo, hi, parent = np.r_[lo, lo2], np.r_[hi1, hi], np.r_[ub, ub]
        lb, ub = _bounds(batch, lo, hi, h, thr if best > 0 else None)
        ub = np.maximum(np.minimum(ub, parent), lb)
        nodes += len(lo)
        i = int(np.argmax(lb))
        if lb[i] > best:
            best, at = float(lb[i]), 0.5 * (lo[i] + hi[i])
        if r in POLISH_ROUNDS:  # a good incumbent early prunes most of the tree
            best, at = polish(grip, h, at, lo0, hi0, best)
    best, at = polish(grip, h, at, lo0, hi0, best)
    upper = max(closed, float(ub.max(initial=0.0)), best)
    if upper <= 0.0:
        return RobustBracket(None, 0.0, None, nodes, "infeasible")
    status = "converged" if upper <= best * (1 + rtol) + 1e-15 else "budget"
    return RobustBracket(best, upper, at, nodes, status)


def polish(grip: Grip, h, x0, lo, hi, value: float) -> tuple[float, np.ndarray]:
    """Nelder–Mead on the exact ``r`` from ``x0`` inside ``[lo, hi]``; the better of start and result."""
    from scipy.optimize import minimize

    if value <= 0:
        return value, np.asarray(x0)
    res = minimize(lambda x: -robust_value(grip, np.clip(x, lo, hi), h), x0, method="Nelder-Mead",
                   options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 400})
    x = np.clip(res.x, lo, hi)
    v = robust_value(grip, x, h)
    return (v, x) if v > value else (value, np.asarray(x0))
