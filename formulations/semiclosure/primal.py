"""The primal game of paper 000 eq. (8) evaluated at one grip, by linear programming (HiGHS).

The opponent picks a unit force ``f`` through G; we answer with finger magnitudes ``x >= 0`` such that
``sum_i x_i (d_i, tau_i) = (-f, 0)``, paying ``sum x`` (L1) or ``max x`` (L-infinity).  The value is
``max_f LP(f)``.  No formula of the NLP is used: the directions are sampled densely and each sample is
refined by the LP's own dual — if ``y`` is the optimal dual at ``f``, then ``LP(-y_xy/|y_xy|) >= |y_xy|
>= LP(f)``, so this ascent climbs to a local maximum (a polar vertex), found from every sample.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.models.closure import highs_module, quiet_highs  # one quiet HiGHS instance per process, shared


@dataclass(frozen=True)
class InnerLP:
    """Optimum of the inner LP at one disturbing force: value, finger forces, dual ``(u, v, w)``."""

    value: float
    forces: np.ndarray | None
    dual: np.ndarray | None


@dataclass(frozen=True)
class PrimalGame:
    """The worst unit disturbing force, the game value there and the finger forces answering it."""

    value: float
    direction: np.ndarray
    forces: np.ndarray | None
    lps: int


def wrench_matrix(directions, torques) -> np.ndarray:
    """3x4 matrix whose columns are the unit wrenches ``(d_x, d_y, tau)``."""
    d = np.asarray(directions, dtype=float)
    return np.vstack([d[:, 0], d[:, 1], np.asarray(torques, dtype=float)])


def _inner_scipy(W: np.ndarray, b: np.ndarray, objective: str):
    """``(value, x, equality duals)`` through ``scipy.optimize.linprog`` (only without highspy)."""
    from scipy.optimize import linprog  # imported here: loading the family must stay cheap

    k = W.shape[1]
    if objective == "total":
        res = linprog(np.ones(k), A_eq=W, b_eq=b, bounds=[(0, None)] * k, method="highs")
        x = None if res.status != 0 else res.x
    else:  # variables (x, z): min z, x_i <= z
        A_ub = np.hstack([np.eye(k), -np.ones((k, 1))])
        res = linprog(np.r_[np.zeros(k), 1.0], A_ub=A_ub, b_ub=np.zeros(k), A_eq=np.hstack([W, np.zeros((3, 1))]),
                      b_eq=b, bounds=[(0, None)] * (k + 1), method="highs")
        x = None if res.status != 0 else res.x[:k]
    if x is None:
        return None
    return float(res.fun), x, np.asarray(res.eqlin.marginals, dtype=float)


def _inner_highs(W: np.ndarray, b: np.ndarray, objective: str):
    """The same LP passed to HiGHS directly (scipy's per-call layer costs several times HiGHS's solve):
    rows ``W x = b`` first (their duals are the answer's), then for the largest force ``x_i - z <= 0``."""
    k = W.shape[1]
    highspy = highs_module()
    inf = highspy.kHighsInf
    if objective == "total":
        A, cost, row_lo, row_hi = W, np.ones(k), b, b
    else:
        A = np.vstack([np.hstack([W, np.zeros((3, 1))]), np.hstack([np.eye(k), -np.ones((k, 1))])])
        cost, row_lo, row_hi = np.r_[np.zeros(k), 1.0], np.r_[b, np.full(k, -inf)], np.r_[b, np.zeros(k)]
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = A.shape[1], A.shape[0]
    lp.col_cost_ = cost
    lp.col_lower_, lp.col_upper_ = np.zeros(A.shape[1]), np.full(A.shape[1], inf)
    lp.row_lower_, lp.row_upper_ = row_lo, row_hi
    lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
    lp.a_matrix_.start_ = np.arange(0, A.size + 1, A.shape[1])
    lp.a_matrix_.index_ = np.tile(np.arange(A.shape[1]), A.shape[0])
    lp.a_matrix_.value_ = A.ravel()
    h = quiet_highs()
    h.passModel(lp)
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return None
    sol = h.getSolution()
    return (float(h.getInfo().objective_function_value), np.asarray(sol.col_value)[:k],
            np.asarray(sol.row_dual, dtype=float)[:3])


def inner_lp(W: np.ndarray, force, objective: str = "total") -> InnerLP:
    """``min sum x`` (or ``min max x``) with ``W x = (-force, 0)``, ``x >= 0``; ``inf`` if none."""
    b = np.r_[-np.asarray(force, dtype=float), 0.0]
    out = (_inner_highs if highs_module() is not None else _inner_scipy)(W, b, objective)
    if out is None:
        return InnerLP(np.inf, None, None)
    return InnerLP(*out)


def _unit(angle: float) -> np.ndarray:
    return np.array([np.cos(angle), np.sin(angle)])


def game(directions, torques, objective: str = "total", samples: int = 36, rtol: float = 1e-12,
         max_steps: int = 50) -> PrimalGame:
    """``max`` over unit forces of the inner LP, by sampling ``samples`` directions plus dual ascent."""
    W = wrench_matrix(directions, torques)
    lps = 0
    best = PrimalGame(-np.inf, _unit(0.0), None, 0)
    seen: set[tuple[float, float]] = set()
    for angle in 2 * np.pi * np.arange(samples) / samples:
        f = _unit(angle)
        for _ in range(max_steps):
            sol = inner_lp(W, f, objective)
            lps += 1
            if not np.isfinite(sol.value):
                return PrimalGame(np.inf, f, None, lps)
            if sol.value > best.value:
                best = PrimalGame(sol.value, f, sol.forces, 0)
            y = sol.dual[:2]
            ny = float(np.linalg.norm(y))
            if ny <= (1 + rtol) * sol.value or ny == 0.0:
                break  # f is a fixed point of the ascent: a local maximum
            f = -y / ny
            key = (round(float(f[0]), 10), round(float(f[1]), 10))
            if key in seen:
                break  # another sample already climbed from here
            seen.add(key)
    return PrimalGame(best.value, best.direction, best.forces, lps)
