"""Symbolic epigraph NLPs of a frictional grasp: maximise ε over the contacts' edge fractions.

**Two contacts, L1** (``friction/2-contacts/l1``): the four primitive wrenches are the vertices of a
tetrahedron, so ε is today's face formula (:mod:`optigrip.formulations.tetrahedron`), pieces
``s·(−1)^m det(others_m)/‖n_m‖`` for closure orientation ``s``; the fixed-edge problem is quasiconcave.

**Any other case** (``friction/{k}-contacts/{m}-wrenches/{quality}``): the hull's facets change with
the grip, so the NLP keeps one row per candidate normal ``u_r(a)`` of
:func:`~optigrip.formulations.friction.geometry.candidate_pairs` (both signs), with its support point
chosen at the current grip: ``t·‖u_r‖ ≤ u_r·Σ_i C_ri ω_i``.  Each row is smooth; with the right choices
``C`` the minimum of the rows is exactly ε (module docstring of ``geometry``), and with stale choices
every row is a lower estimate of ``h(u_r)``, so the NLP's t never exceeds the true ε at its answer.  The
caller re-chooses ``C`` at the answer and re-solves until the choices are stable (the active facet set
is then consistent, and t = ε there).  ``C`` is a parameter, so one compiled structure serves every
re-solve and every candidate with the same contact count.

For two contacts a jaw-width row ``on·(‖p_1 − p_2‖² − W²)/W² ≤ 0`` is always present (``on = 0``: no limit).
"""
from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.friction.geometry import candidate_pairs
from optigrip.formulations.tetrahedron import faces


def _wrenches(p, at, m: int, per: int):
    D = [p[2 * i:2 * i + 2] for i in range(m)]
    Z0, Z1 = p[2 * m:3 * m], p[3 * m:4 * m]
    return [ca.vertcat(D[i][0], D[i][1], Z0[i] + Z1[i] * at[i // per]) for i in range(m)]


def _width_row(p, at, off: int):
    """``(‖p_1 − p_2‖² − W²) / W² ≤ 0`` when on (relative to the jaw's opening, so Ipopt's constraint
    tolerance is the same fraction of the width at every scale), ``0`` when off (``W² = 0``)."""
    s1, v1, s2, v2 = (p[off + 2 * j:off + 2 * j + 2] for j in range(4))
    w2, on = p[off + 8], p[off + 9]
    d = (s1 + at[0] * v1) - (s2 + at[1] * v2)
    return on * (ca.dot(d, d) - w2) / (w2 + 1.0 - on)


N_WIDTH = 10


@cache
def tetra_nlp() -> SymbolicNLP:
    """Two contacts, L1: the tetrahedron faces; parameters D (8), Z0 (4), Z1 (4), width (10), s."""
    m, per = 4, 2
    at = ca.SX.sym("at", 2)
    p = ca.SX.sym("p", 4 * m + N_WIDTH + 1)
    s = p[4 * m + N_WIDTH]
    w = _wrenches(p, at, m, per)
    pieces = [Ratio(num=s * f.signed_det, den=ca.norm_2(f.normal)) for f in faces(w)]
    return lift("friction/2-contacts/l1", at, p, pieces, sense="max", x_names=["at[0]", "at[1]"],
                p_names=[f"p[{i}]" for i in range(p.numel())], extra_g=[_width_row(p, at, 4 * m)],
                extra_lbg=[-np.inf], extra_ubg=[0.0], extra_names=["jaw_width"])


@cache
def rows_nlp(k: int, per: int, quality: str) -> SymbolicNLP:
    """Candidate-normal rows; parameters D (2m), Z0 (m), Z1 (m), C (R×m, row-major), width (k = 2)."""
    m = k * per
    q = candidate_pairs(m, per, quality)
    R = 2 * len(q)
    n_width = N_WIDTH if k == 2 else 0
    at = ca.SX.sym("at", k)
    p = ca.SX.sym("p", 4 * m + R * m + n_width)
    t = ca.SX.sym("t")
    w = _wrenches(p, at, m, per) + [ca.SX.zeros(3)]
    C = p[4 * m:4 * m + R * m]
    rows = []
    for r in range(R):
        a1, b1, a2, b2 = q[r % len(q)]
        n = ca.cross(w[b1] - w[a1], w[b2] - w[a2]) * (1.0 if r < len(q) else -1.0)
        sup = sum(C[r * m + i] * w[i] for i in range(m))
        rows.append(t * ca.sqrt(ca.dot(n, n) + 1e-18) - ca.dot(n, sup))
    g, lbg, ubg = rows, [-np.inf] * R, [0.0] * R
    if k == 2:
        g.append(_width_row(p, at, 4 * m + R * m))
        lbg.append(-np.inf)
        ubg.append(0.0)
    x = ca.vertcat(at, t)
    return SymbolicNLP(key=f"friction/{k}-contacts/{m}-wrenches/{quality}", x=x, p=p, f=-t, g=ca.vertcat(*g),
                       lbg=np.array(lbg), ubg=np.array(ubg), x_names=tuple(f"at[{i}]" for i in range(k)) + ("t",),
                       p_names=tuple(f"p[{i}]" for i in range(p.numel())),
                       g_names=tuple(f"facet_row[{r}]" for r in range(R)) + (("jaw_width",) if k == 2 else ()))


def support_choice(W: np.ndarray, quality: str, per: int) -> np.ndarray:
    """``C`` (R×m): for each signed candidate normal at wrenches ``W``, the support point's coefficients."""
    m = len(W)
    q = candidate_pairs(m, per, quality)
    P = np.vstack([W, np.zeros(3)])
    n = np.cross(P[q[:, 1]] - P[q[:, 0]], P[q[:, 3]] - P[q[:, 2]])
    U = np.vstack([n, -n])
    dots = U @ W.T
    C = np.zeros((len(U), m))
    if quality == "l1":
        C[np.arange(len(U)), dots.argmax(1)] = 1.0
        return C
    k = m // per
    for c in range(k):
        block = dots[:, c * per:(c + 1) * per]
        best = block.argmax(1)
        pos = block.max(1) > 0
        C[np.arange(len(U))[pos], c * per + best[pos]] = 1.0
    return C
