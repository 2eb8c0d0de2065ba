"""The symbolic semiclosure NLP: paper 000's min-max-min game after the LP dual (docs/theory.md §3, §3.2).

For fixed edges the inner ``min sum x`` (or ``min max x``) is dualised and its worst unit force is
taken at the polar vertices, so the game value of a grip is a max of ratios ``num / den``:

* ``total`` (L1): one ratio per face ``m`` of the wrench tetrahedron, ``||(n_m)_xy|| / (s D_m)``;
* ``max`` (L-infinity): one ratio per pair ``{i, j}`` and ``k`` not in it, ``||(w_i x w_j)_xy|| / |D_ijk|``,
  where ``|D_ijk| = s D_l`` with ``l`` the fourth index (closure fixes the sign).

Every numerator and denominator is *homogeneous linear* in the four torques, so the value is
scale-free and is undefined (0/0) at the all-zero-torque grip, near which a plain NLP over the
fractions is badly conditioned.  The formulation therefore works on the rays through the torque box
(a perspective of the fraction box): variables ``y`` (a ray, normalised by ``sum_m s D_m(y) = 1``,
which excludes the degenerate point) and a scale ``sigma >= 0`` with ``tau = sigma * y`` in the box.
The value depends on ``y`` alone, so it stays well scaled however small the torques of the optimum;
``sigma`` (not ``1 / sigma``) keeps the box rows bounded, so the barrier does not drive the torques to
zero.  The grip maps back through ``tau = sigma * y`` to the edge fractions.  The ratios are lifted
with the one epigraph helper (``min t``).

Parameters: per finger ``(d_x, d_y, tau_lo, tau_hi)`` and the closure orientation ``s``.  One
structure per objective, whatever the polygon or the edges.
"""
from __future__ import annotations

from functools import cache
from itertools import combinations

import casadi as ca
import numpy as np

from optigrip.formulations.backend import Instance
from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.tetrahedron import faces, wrench

OBJECTIVES = ("total", "max")
P_PER_FINGER = ("dx", "dy", "tau_lo", "tau_hi")
PAIRS = tuple(combinations(range(4), 2))

#: Smoothing of the Euclidean norm so that its derivative exists at 0 (y is O(1) after normalising).
EPS = 1e-9
#: Valid lower bounds of the game value: a unit force needs ``sum x >= |sum x d| = 1``, ``max x >= sum x / 4``.
T_LOWER = {"total": 1.0, "max": 0.25}


def _norm_xy(v) -> ca.SX:
    return ca.sqrt(v[0] ** 2 + v[1] ** 2 + EPS ** 2)


def pieces(w, s, objective: str) -> list[Ratio]:
    """The ratios whose maximum is the game value of wrenches ``w`` in closure orientation ``s``."""
    fs = faces(w)
    if objective == "total":
        return [Ratio(_norm_xy(f.normal), s * f.signed_det) for f in fs]
    return [Ratio(_norm_xy(ca.cross(w[i], w[j])), s * fs[l].signed_det)
            for i, j in PAIRS for l in range(4) if l not in (i, j)]


def _symbols():
    x = ca.SX.sym("x", 5)  # y[0..3], sigma
    p = ca.SX.sym("p", 4 * len(P_PER_FINGER) + 1)
    y, sigma, s = x[:4], x[4], p[16]
    w = [wrench(ca.vertcat(p[4 * i], p[4 * i + 1]), y[i], 1.0) for i in range(4)]
    return x, p, y, sigma, s, w


def _det_sum(w, s):
    """``sum_m s D_m``: positive in closure, and the scale the rays are normalised by."""
    return s * sum(f.signed_det for f in faces(w))


@cache
def build(objective: str = "total") -> SymbolicNLP:
    """The epigraph NLP of one objective (built once; the key depends on nothing but the objective)."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    x, p, y, sigma, s, w = _symbols()
    lo = [p[4 * i + 2] for i in range(4)]
    hi = [p[4 * i + 3] for i in range(4)]
    box = [sigma * y[i] - lo[i] for i in range(4)] + [hi[i] - sigma * y[i] for i in range(4)]
    normalise = _det_sum(w, s) - 1
    p_names = tuple(f"{name}[{i}]" for i in range(4) for name in P_PER_FINGER) + ("s",)
    return lift(f"semiclosure/{objective}", x, p, pieces(w, s, objective), sense="min",
                x_names=tuple(f"y[{i}]" for i in range(4)) + ("sigma",), p_names=p_names,
                extra_g=[*box, normalise], extra_lbg=[0.0] * 8 + [0.0], extra_ubg=[np.inf] * 8 + [0.0],
                extra_names=[f"box_lo[{i}]" for i in range(4)] + [f"box_hi[{i}]" for i in range(4)]
                + ["normalise"])


@cache
def value_function(objective: str = "total") -> ca.Function:
    """``(torques, p) -> (numerators, denominators, sum_m s D_m)`` of the NLP's own pieces (for starts
    and for re-evaluating a mapped-back grip, not for checks)."""
    x, p, y, sigma, s, w = _symbols()
    ps = pieces(w, s, objective)
    return ca.Function(f"semiclosure_value_{objective}", [y, p],
                       [ca.vertcat(*(r.num for r in ps)), ca.vertcat(*(r.den for r in ps)), _det_sum(w, s)])


def _evaluate(objective: str, torques, p) -> tuple[float, float]:
    """(game value, ``sum_m s D_m``) at ``torques``; the value is ``inf`` outside closure."""
    num, den, total = (np.asarray(v, dtype=float).ravel() for v in value_function(objective)(torques, p))
    return (float(np.max(num / den)) if np.all(den > 0) else np.inf), float(total[0])


def value(objective: str, torques, p) -> float:
    """The game value at ``torques`` by the NLP's pieces; ``inf`` outside closure."""
    return _evaluate(objective, torques, p)[0]


def parameters(directions, tau_lo, tau_hi, orientation: int) -> np.ndarray:
    """Pack per-finger directions and torque-box ends, then the orientation, in parameter order."""
    rows = [[d[0], d[1], a, b] for d, a, b in zip(directions, tau_lo, tau_hi)]
    return np.r_[np.asarray(rows, dtype=float).ravel(), float(orientation)]


def instance(objective: str, p: np.ndarray, torques0) -> Instance:
    """One solve started at the (closure) grip ``torques0``, scaled onto the normalisation."""
    tau = np.asarray(torques0, dtype=float)
    t0, total = _evaluate(objective, tau, p)
    sigma0 = total if total > 0 else 1.0  # not a closure grip: an infeasible start, Ipopt copes
    t0 = max(t0, T_LOWER[objective]) if total > 0 and np.isfinite(t0) else 10.0
    return Instance(p=p, x0=np.r_[tau / sigma0, sigma0, t0],
                    lbx=np.r_[np.full(4, -np.inf), 0.0, T_LOWER[objective]],
                    ubx=np.r_[np.full(4, np.inf), np.inf, np.inf])


def torques(x) -> np.ndarray:
    """Map a solution ``[y; sigma; t]`` back to the torques ``tau = sigma * y``."""
    x = np.asarray(x, dtype=float)
    return x[:4] * x[4]
