"""The closure sign test over a box of torques (paper 000 §3.4; docs/theory.md §3): a cheap LP that decides
whether four frictionless fingers on given lines can reach force closure (= semiclosure feasibility).
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass

import numpy as np

_HIGHS = None


def highs_module():
    """``highspy``, imported on first use (its import alone takes ~0.2 s, which a solve that needs no LP
    should not pay), or None when it is not installed (then scipy's ``linprog`` is the route)."""
    try:
        import highspy
    except ImportError:
        return None
    return highspy


def new_quiet_highs():
    """A new HiGHS instance with its output off: its banner goes to the C-level stdout at creation, so that
    is silenced here (``--json`` output stays clean); needs :func:`highs_module`."""
    highspy = highs_module()
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            h = highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    h.setOptionValue("output_flag", False)
    return h


def quiet_highs():
    """One quiet HiGHS instance per process (:func:`new_quiet_highs`), reused for every LP."""
    global _HIGHS
    if _HIGHS is None:
        _HIGHS = new_quiet_highs()
    return _HIGHS


def _margin_lp(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, s: int):
    """``max δ`` s.t. ``s (A at + b) ≥ δ``, ``δ ≤ 1``, ``lo ≤ at ≤ hi``: ``(ok, at, δ)``, HiGHS called
    directly (a sixth of ``scipy.optimize.linprog``'s per-call time on this 5-variable LP)."""
    A_ub = np.hstack([-s * A, np.ones((4, 1))])
    highspy = highs_module()
    if highspy is None:
        from scipy.optimize import linprog  # only without highspy: scipy.optimize is slow to import

        res = linprog(np.r_[np.zeros(4), -1.0], A_ub=A_ub, b_ub=s * b,
                      bounds=list(zip(lo, hi)) + [(None, 1.0)], method="highs")
        return res.status == 0, (res.x[:4] if res.status == 0 else None), (-res.fun if res.status == 0 else None)
    h = quiet_highs()
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = 5, 4
    lp.col_cost_ = np.r_[np.zeros(4), -1.0]
    lp.col_lower_ = np.r_[lo, -highspy.kHighsInf]
    lp.col_upper_ = np.r_[hi, 1.0]
    lp.row_lower_ = np.full(4, -highspy.kHighsInf)
    lp.row_upper_ = s * b
    lp.a_matrix_.format_ = highspy.MatrixFormat.kRowwise
    lp.a_matrix_.start_ = np.arange(0, 21, 5)
    lp.a_matrix_.index_ = np.tile(np.arange(5), 4)
    lp.a_matrix_.value_ = A_ub.ravel()
    h.passModel(lp)
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return False, None, None
    x = np.asarray(h.getSolution().col_value)
    return True, x[:4], float(x[4])


def _margin_1d(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, s: int):
    """:func:`_margin_lp` in closed form when at most one fraction is free (``lo == hi`` elsewhere): the
    maximum over an interval of the minimum of affine functions is attained at an end or where two of
    them cross, so evaluating those points is exact (no LP, no solver import)."""
    free = np.flatnonzero(hi > lo)
    at = lo.astype(float).copy()
    if not len(free):
        return True, at, float(min((s * (A @ at + b)).min(), 1.0))
    k = free[0]
    at[k] = 0.0
    rows_a, rows_b = s * A[:, k], s * (A @ at + b)  # each row: rows_a * at[k] + rows_b
    xs = [lo[k], hi[k]]
    for i in range(len(b)):
        for j in range(i + 1, len(b)):
            da = rows_a[i] - rows_a[j]
            if da != 0:
                x = (rows_b[j] - rows_b[i]) / da
                if lo[k] < x < hi[k]:
                    xs.append(x)
    xs = np.array(xs)
    vals = np.minimum((rows_a[None, :] * xs[:, None] + rows_b[None, :]).min(axis=1), 1.0)
    m = int(np.argmax(vals))
    at[k] = xs[m]
    return True, at, float(vals[m])


@dataclass(frozen=True)
class FingerLine:
    """A finger whose torque is affine in one fraction: ``tau = tau0 + at * tau1``, ``at`` in [lo, hi]."""

    direction: np.ndarray
    tau0: float
    tau1: float
    lo: float = 0.0
    hi: float = 1.0

    def torque(self, at: float) -> float:
        return self.tau0 + at * self.tau1


def signed_dets_affine(lines, torque_weight: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)`` with ``(-1)^m det(others_m) = A[m] @ at + b[m]`` for the four fingers ``lines``.

    det(w_a, w_b, w_c) expands along the torque row: ``sum_k lambda * tau_k * cross(d_other, d_other')``
    with the cyclic sign, which is affine in the fractions.
    """
    A = np.zeros((4, 4))
    b = np.zeros(4)
    for m in range(4):
        idx = [k for k in range(4) if k != m]
        sign = (-1) ** m
        for pos, k in enumerate(idx):
            i, j = idx[(pos + 1) % 3], idx[(pos + 2) % 3]
            di, dj = lines[i].direction, lines[j].direction
            cof = torque_weight * (di[0] * dj[1] - di[1] * dj[0])  # cofactor of tau_k (cyclic order)
            A[m, k] += sign * cof * lines[k].tau1
            b[m] += sign * cof * lines[k].tau0
    return A, b


@dataclass(frozen=True)
class ClosureTest:
    """Outcome of the sign test: feasible orientation ``s`` and a witness of fractions (or None)."""

    feasible: bool
    orientation: int
    witness: np.ndarray | None
    margin: float


def closure_lp(lines, torque_weight: float = 1.0, tol: float = 1e-9, orientations=(1, -1)) -> ClosureTest:
    """Is there ``at`` in the box with ``s * (-1)^m det_m(at) > 0`` for all m, for ``s = +1`` or ``-1``?

    Solves ``max delta`` s.t. ``s * (A at + b) >= delta``, ``delta <= 1`` for each orientation and keeps
    the better; the witness is the LP's ``at`` (a closure grip, a good NLP start).  ``orientations``
    restricts the test to some of ``s = +1, -1`` (e.g. ``(-1,)`` to test one orientation alone).
    """
    A, b = signed_dets_affine(lines, torque_weight)
    lo = np.array([ln.lo for ln in lines])
    hi = np.array([ln.hi for ln in lines])
    best = ClosureTest(False, orientations[0], None, -np.inf)
    margin = _margin_1d if int(np.sum(hi > lo)) <= 1 else _margin_lp
    for s in orientations:
        ok, at, delta = margin(A, b, lo, hi, s)
        if ok and delta > best.margin:
            best = ClosureTest(bool(delta > tol), s, at, delta)
    return best


def directions_can_close(directions, tol: float = 1e-12) -> bool:
    """Necessary test: four force directions positively span the plane (no half-plane holds them all)."""
    d = np.asarray(directions, dtype=float)
    ang = np.sort(np.arctan2(d[:, 1], d[:, 0]))
    gaps = np.diff(np.r_[ang, ang[0] + 2 * np.pi])
    return bool(gaps.max() < np.pi - tol)


def multisets(n_edges: int, size: int = 4, min_distinct: int = 3):
    """All size-multisets of edge indices with at least ``min_distinct`` distinct edges, sorted."""
    from itertools import combinations_with_replacement

    return [c for c in combinations_with_replacement(range(n_edges), size) if len(set(c)) >= min_distinct]

