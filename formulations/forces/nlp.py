"""Symbolic CasADi NLPs of the forces family, solved by Ipopt through the backend.

**Friction requirement** (``forces/requirement/{k}-contacts``): contact forces ``f_i = fn_i n_i + ft_i t_i``
with ``Σ fn = 1``, ``fn ≥ 0``, in equilibrium (``Σ f_i = 0``, ``Σ cross(p_i − G, f_i) = 0``); each
contact's place ``p_i = s_i + a_i v_i`` enters through ``g_i = a_i fn_i`` with ``lo_i fn_i ≤ g_i ≤ hi_i fn_i``
(exact, since the torque of ``f_i`` is ``cross(s_i − G, f_i) + g_i cross(v_i, n_i)``; fixed contacts have
``lo = hi``).  Minimise the largest ``|ft_i| / fn_i`` over the contacts taking μ (the epigraph ``lift``);
contacts at their own μ_i keep ``|ft_i| ≤ μ_i fn_i``.  Parameters per contact: ``n, t`` (4), the weighted
torques ``λ cross(s − G, n)``, ``λ cross(s − G, t)``, ``λ cross(v, n)`` (3), ``lo, hi`` (2), ``w`` (1: takes
μ, 0: own μ) and ``μ_i`` (1).

**Contact forces** (``forces/contact/{k}-contacts/{objective}``): ``fn ≥ 0``, ``|ft_i| ≤ μ_i fn_i``, the
contact forces balance the load ``w`` (``Σ f_i + w_f = 0``, torques weighted by λ); minimise ``Σ fn``
(total) or the largest ``fn`` (max, through ``lift``).  Parameters per contact: ``n, t, λτ_n, λτ_t, μ_i``
(7); then the load (3).

**Resistance polar** (``forces/polar/{k}-contacts``): the same contacts, the load ``s·u`` of a unit
direction ``u`` (3 parameters), ``0 ≤ fn ≤ F`` as bounds; maximise ``s``.
"""
from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift

REQ_PER = 11
FORCE_PER = 7


@cache
def requirement_nlp(k: int) -> SymbolicNLP:
    """The lifted requirement NLP of ``k`` contacts; variables ``[fn (k), ft (k), g (k), t]``."""
    fn, ft, g = ca.SX.sym("fn", k), ca.SX.sym("ft", k), ca.SX.sym("g", k)
    p = ca.SX.sym("p", REQ_PER * k)
    P = [p[REQ_PER * i:REQ_PER * (i + 1)] for i in range(k)]
    force = sum((fn[i] * P[i][0:2] + ft[i] * P[i][2:4] for i in range(k)), ca.SX.zeros(2))
    torque = sum(fn[i] * P[i][4] + ft[i] * P[i][5] + g[i] * P[i][6] for i in range(k))
    pieces, rows, names = [], [], []
    for i in range(k):
        w, own = P[i][9], P[i][10]
        pieces += [Ratio(num=w * ft[i], den=fn[i]), Ratio(num=-w * ft[i], den=fn[i])]
        rows += [g[i] - P[i][8] * fn[i], P[i][7] * fn[i] - g[i],
                 (1 - w) * (ft[i] - own * fn[i]), (1 - w) * (-ft[i] - own * fn[i])]
        names += [f"place_hi[{i}]", f"place_lo[{i}]", f"own_cone+[{i}]", f"own_cone-[{i}]"]
    eq = [force[0], force[1], torque, ca.sum1(fn) - 1]
    x = ca.vertcat(fn, ft, g)
    return lift(f"forces/requirement/{k}-contacts", x, p, pieces, sense="min",
                x_names=[f"fn[{i}]" for i in range(k)] + [f"ft[{i}]" for i in range(k)] + [f"g[{i}]" for i in range(k)],
                p_names=[f"p[{i}]" for i in range(REQ_PER * k)],
                extra_g=eq + rows, extra_lbg=[0.0] * 4 + [-np.inf] * len(rows), extra_ubg=[0.0] * (4 + len(rows)),
                extra_names=["force_x", "force_y", "torque", "sum_fn"] + names, t_name="mu")


def _equilibrium(fn, ft, P, load, k):
    force = sum((fn[i] * P[i][0:2] + ft[i] * P[i][2:4] for i in range(k)), ca.SX.zeros(2)) + load[0:2]
    torque = sum(fn[i] * P[i][4] + ft[i] * P[i][5] for i in range(k)) + load[2]
    cones = []
    for i in range(k):
        cones += [ft[i] - P[i][6] * fn[i], -ft[i] - P[i][6] * fn[i]]
    return [force[0], force[1], torque], cones


@cache
def force_nlp(k: int, objective: str) -> SymbolicNLP:
    """The contact-force NLP of ``k`` contacts; variables ``[fn (k), ft (k)]`` (+ ``t`` for ``max``)."""
    fn, ft = ca.SX.sym("fn", k), ca.SX.sym("ft", k)
    p = ca.SX.sym("p", FORCE_PER * k + 3)
    P = [p[FORCE_PER * i:FORCE_PER * (i + 1)] for i in range(k)]
    eq, cones = _equilibrium(fn, ft, P, p[FORCE_PER * k:], k)
    x = ca.vertcat(fn, ft)
    x_names = [f"fn[{i}]" for i in range(k)] + [f"ft[{i}]" for i in range(k)]
    g_names = ["force_x", "force_y", "torque"] + [f"cone{s}[{i}]" for i in range(k) for s in "+-"]
    key = f"forces/contact/{k}-contacts/{objective}"
    p_names = tuple(f"p[{i}]" for i in range(p.numel()))
    if objective == "max":
        return lift(key, x, p, [Ratio(num=fn[i], den=ca.SX(1)) for i in range(k)], sense="min", x_names=x_names,
                    p_names=p_names, extra_g=eq + cones, extra_lbg=[0.0] * 3 + [-np.inf] * (2 * k),
                    extra_ubg=[0.0] * (3 + 2 * k), extra_names=g_names)
    return SymbolicNLP(key=key, x=x, p=p, f=ca.sum1(fn), g=ca.vertcat(*eq, *cones),
                       lbg=np.r_[np.zeros(3), np.full(2 * k, -np.inf)], ubg=np.zeros(3 + 2 * k),
                       x_names=tuple(x_names), p_names=p_names, g_names=tuple(g_names))


@cache
def polar_nlp(k: int) -> SymbolicNLP:
    """The resistance-polar NLP: maximise ``s`` with the load ``s·u``; variables ``[fn (k), ft (k), s]``."""
    fn, ft, s = ca.SX.sym("fn", k), ca.SX.sym("ft", k), ca.SX.sym("s")
    p = ca.SX.sym("p", FORCE_PER * k + 3)
    P = [p[FORCE_PER * i:FORCE_PER * (i + 1)] for i in range(k)]
    eq, cones = _equilibrium(fn, ft, P, s * p[FORCE_PER * k:], k)
    return SymbolicNLP(key=f"forces/polar/{k}-contacts", x=ca.vertcat(fn, ft, s), p=p, f=-s,
                       g=ca.vertcat(*eq, *cones), lbg=np.r_[np.zeros(3), np.full(2 * k, -np.inf)],
                       ubg=np.zeros(3 + 2 * k),
                       x_names=tuple([f"fn[{i}]" for i in range(k)] + [f"ft[{i}]" for i in range(k)] + ["s"]),
                       p_names=tuple(f"p[{i}]" for i in range(p.numel())),
                       g_names=tuple(["force_x", "force_y", "torque"] + [f"cone{c}[{i}]" for i in range(k)
                                                                          for c in "+-"]))
