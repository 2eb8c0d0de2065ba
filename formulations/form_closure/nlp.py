"""The symbolic form-closure NLP: min over torques of max over load points v of the semiclosure ratios
with torques about v (docs/theory.md §9), for fixed edges.

As in :mod:`optigrip.formulations.semiclosure.nlp` the variables are a ray ``y`` through the torque box
with its scale ``kappa`` (``kappa lo <= y <= kappa hi``) normalised by ``sum_m s D_m(y) = 1``; about load
point ``v`` the torques are ``y - kappa c_v`` (a shear: the ``D_m`` do not change).  The NLP is the polish
and second route beside the bisection certificate (:mod:`.certificate`), which decides every candidate:
a local method on this max of ratios can stall above the optimum.

Parameters: per finger ``(d_x, d_y, tau_lo, tau_hi)``, the orientation ``s``, then ``c_vi`` row by row.
One structure per objective and number of load points.
"""
from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from optigrip.formulations.backend import Instance
from optigrip.formulations.epigraph import SymbolicNLP, lift
from optigrip.formulations.semiclosure.nlp import OBJECTIVES, P_PER_FINGER, T_LOWER, pieces
from optigrip.formulations.tetrahedron import faces, wrench


@cache
def build(objective: str = "total", n_points: int = 1) -> SymbolicNLP:
    """The epigraph NLP of one objective over ``n_points`` load points (built once per key)."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    x = ca.SX.sym("x", 5)
    p = ca.SX.sym("p", 17 + 4 * n_points)
    y, kappa, s = x[:4], x[4], p[16]
    d = [ca.vertcat(p[4 * i], p[4 * i + 1]) for i in range(4)]
    lo = [p[4 * i + 2] for i in range(4)]
    hi = [p[4 * i + 3] for i in range(4)]
    ratios = []
    for v in range(n_points):
        c = p[17 + 4 * v: 21 + 4 * v]
        w = [wrench(d[i], y[i] - kappa * c[i], 1.0) for i in range(4)]
        ratios.extend(pieces(w, s, objective))
    w0 = [wrench(d[i], y[i], 1.0) for i in range(4)]
    normalise = s * sum(f.signed_det for f in faces(w0)) - 1
    box = [y[i] - kappa * lo[i] for i in range(4)] + [kappa * hi[i] - y[i] for i in range(4)]
    p_names = (tuple(f"{name}[{i}]" for i in range(4) for name in P_PER_FINGER) + ("s",)
               + tuple(f"c[{v}][{i}]" for v in range(n_points) for i in range(4)))
    return lift(f"form-closure/{objective}/{n_points}", x, p, ratios, sense="min",
                x_names=tuple(f"y[{i}]" for i in range(4)) + ("kappa",), p_names=p_names,
                extra_g=[*box, normalise], extra_lbg=[0.0] * 9, extra_ubg=[np.inf] * 8 + [0.0],
                extra_names=[f"box_lo[{i}]" for i in range(4)] + [f"box_hi[{i}]" for i in range(4)]
                + ["normalise"])


def parameters(directions, tau_lo, tau_hi, orientation: int, shift) -> np.ndarray:
    """Pack directions, torque-box ends, orientation and the shifts (one row per load point)."""
    rows = [[d[0], d[1], a, b] for d, a, b in zip(directions, tau_lo, tau_hi)]
    return np.r_[np.asarray(rows, dtype=float).ravel(), float(orientation), np.asarray(shift, float).ravel()]


def instance(objective: str, p: np.ndarray, torques0, det_sum: float, value0: float) -> Instance:
    """One solve started at the closure grip ``torques0`` (``det_sum = sum_m s D_m`` there, > 0)."""
    tau = np.asarray(torques0, dtype=float)
    y0, kappa0 = tau / det_sum, 1.0 / det_sum  # D is linear in the torques: sum s D(y0) = 1
    t0 = max(value0, T_LOWER[objective]) if np.isfinite(value0) else 10.0
    return Instance(p=p, x0=np.r_[y0, kappa0, t0], lbx=np.r_[np.full(4, -np.inf), 0.0, T_LOWER[objective]],
                    ubx=np.full(6, np.inf))


def torques(x) -> np.ndarray:
    """Map a solution ``[y; kappa; t]`` back to the torques ``tau = y / kappa``."""
    x = np.asarray(x, dtype=float)
    return x[:4] / x[4]
