"""Symbolic NLPs of three-finger prehension (docs/theory.md §2), one per structure.

*Triples* of features (edges ``E`` and reflex vertices ``V``, edges first): variables the common point
``H`` of the lines of action and the epigraph variable ``t``.  *Anti-parallel pairs* (``AP``): variables
the three edge fractions (finger 1 on edge a, fingers 2 and 3 on edge b) and ``t``.

With ``A`` the signed area of the contact triangle, ``A_i`` the area with contact i replaced by G
(so ``lambda_i = A_i / A``) and ``S_i`` unnormalised Lami shares (``sigma_i = S_i / sum S``), the
quality ``Q = min_i sigma_i / |lambda_i|`` is lifted with the determinant cleared:

* ``total``: ``t * (+-A_i) * sum S <= S_i * sA * A``  (t = Q, force = W / (mu t));
* ``max``:   ``t * (+-A_i) * S_k  <= S_i * sA * A``  for all i, k  (t = Q / max sigma, force = W / (mu t)).

For pairs the factor ``s3 - s2`` common to ``A`` and ``sum S`` is cleared as well (see
:func:`antiparallel_nlp`).

``sA`` (sign of A), the orientation ``o`` of the directions and each vertex's ``side`` (+1 ahead:
H - V in the normal cone; -1 behind, the Departure of docs/theory.md §2) are parameters, so one compiled solver serves
every sign pattern.  Structure keys depend only on feature kinds and the objective.
"""
from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from optigrip.formulations.backend import Instance
from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift

EDGE_P = ("ax", "ay", "ex", "ey", "nx", "ny", "lo", "hi")
VERTEX_P = ("vx", "vy", "nax", "nay", "nbx", "nby", "side", "delta")
COMMON_P = ("Gx", "Gy", "o", "sA")
AP_P = ("aax", "aay", "eax", "eay", "abx", "aby", "ebx", "eby", "Gx", "Gy", "sA", "delta")
T_MAX = 10.0


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _area(a, b, c):
    return _cross(b - a, c - a)


def _pieces(points, shares, G, sA, objective: str) -> list[Ratio]:
    p1, p2, p3 = points
    A = _area(p1, p2, p3)
    A_i = (_area(G, p2, p3), _area(p1, G, p3), _area(p1, p2, G))
    total = shares[0] + shares[1] + shares[2]
    pieces = []
    for i in range(3):
        scales = [total] if objective == "total" else list(shares)
        for scale in scales:
            for sgn in (1, -1):
                pieces.append(Ratio(num=shares[i] * sA * A, den=sgn * A_i[i] * scale))
    return pieces


@cache
def triple_nlp(kinds: str, objective: str = "total") -> SymbolicNLP:
    """The NLP over ``H`` for three features of the given kinds (edges first, e.g. ``"EEV"``)."""
    if sorted(kinds) != list(kinds) or len(kinds) != 3 or set(kinds) - {"E", "V"}:
        raise ValueError(f"kinds must be 3 letters E/V, edges first, got {kinds!r}")
    H = ca.SX.sym("H", 2)
    p_names, blocks = [], []
    for k, kind in enumerate(kinds):
        names = EDGE_P if kind == "E" else VERTEX_P
        blocks.append(ca.SX.sym(f"f{k}", len(names)))
        p_names += [f"f{k}.{n}" for n in names]
    common = ca.SX.sym("c", len(COMMON_P))
    p_names += list(COMMON_P)
    G, o, sA = common[0:2], common[2], common[3]

    points, dirs, norms, g, names = [], [], [], [], []
    for k, (kind, q) in enumerate(zip(kinds, blocks)):
        if kind == "E":
            a, e, n, lo, hi = q[0:2], q[2:4], q[4:6], q[6], q[7]
            frac = ca.dot(e, H - a) / ca.dot(e, e)
            points.append(a + frac * e)
            dirs.append(n)
            norms.append(1)
            g += [frac - lo, hi - frac]
            names += [f"finger{k}.at>=lo", f"finger{k}.at<=hi"]
        else:
            v, na, nb, side, delta = q[0:2], q[2:4], q[4:6], q[6], q[7]
            d = side * (H - v)
            points.append(v)
            dirs.append(d)
            norms.append(ca.sqrt(ca.dot(d, d)))
            g += [_cross(d, nb), _cross(na, d), ca.dot(d, na + nb) - delta]
            names += [f"finger{k}.cone_b", f"finger{k}.cone_a", f"finger{k}.off_vertex"]
    crosses = [o * _cross(dirs[(i + 1) % 3], dirs[(i + 2) % 3]) for i in range(3)]
    shares = [crosses[i] * norms[i] for i in range(3)]
    for i in range(3):
        if "V" in (kinds[(i + 1) % 3], kinds[(i + 2) % 3]):
            g.append(crosses[i])
            names.append(f"span[{i}]")
    return lift(f"prehension/{kinds}/{objective}", H, ca.vertcat(*blocks, common),
                _pieces(points, shares, G, sA, objective), sense="max", x_names=("Hx", "Hy"),
                p_names=p_names, extra_g=g, extra_lbg=[0.0] * len(g), extra_ubg=[np.inf] * len(g),
                extra_names=names)


@cache
def antiparallel_nlp(objective: str = "total") -> SymbolicNLP:
    """The NLP over the fractions ``(x1, x2, x3)``: finger 1 on edge a, fingers 2 and 3 on edge b."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", len(AP_P))
    aa, ea, ab, eb, G, sA, delta = p[0:2], p[2:4], p[4:6], p[6:8], p[8:10], p[10], p[11]
    p1, p2, p3 = aa + x[0] * ea, ab + x[1] * eb, ab + x[2] * eb
    u = eb / ca.sqrt(ca.dot(eb, eb))
    s2, s3 = ca.dot(u, p3 - p1), ca.dot(u, p1 - p2)  # lever rule: F1 : F2 : F3 = (s2 + s3) : s2 : s3
    shares = [s2 + s3, s2, s3]
    # A = (s3 - s2) * d and sum S = 2 (s3 - s2): the common factor is cleared, otherwise fingers 2 and 3
    # meeting would satisfy every epigraph row with any t.  Here max sigma = sigma_1 = 1/2 always.
    d = _cross(p2 - p1, u)
    A_i = (_area(G, p2, p3), _area(p1, G, p3), _area(p1, p2, G))
    scale = 2.0 if objective == "total" else 1.0
    pieces = [Ratio(num=shares[i] * sA * d, den=sgn * A_i[i] * scale) for i in range(3) for sgn in (1, -1)]
    return lift(f"prehension/AP/{objective}", x, p, pieces, sense="max", x_names=("at1", "at2", "at3"),
                p_names=AP_P, extra_g=[s2, s3, s2 + s3 - delta], extra_lbg=[0.0, 0.0, 0.0],
                extra_ubg=[np.inf] * 3, extra_names=["order[2<1]", "order[1<3]", "apart[2,3]"])


# --- instances: numbers into the parameter vector (no numerics beyond packing) ---------------------
def triple_params(features, o: float, sA: float, sides, delta: float = 1e-7) -> np.ndarray:
    """Parameter vector for :func:`triple_nlp`; ``sides`` gives +1/-1 per vertex feature, in order.

    Features are in the local frame, where G is the origin.
    """
    out, sides = [], list(sides)
    for f in features:
        if f.kind == "E":
            out += [*f.a, *f.e, *f.n, f.lo, f.hi]
        else:
            out += [*f.a, *f.na, *f.nb, sides.pop(0), delta]
    return np.array(out + [0.0, 0.0, o, sA], dtype=float)


def triple_instance(features, H0, o: float, sA: float, sides, box: float = 10.0, t0: float = 0.0) -> Instance:
    """An instance of :func:`triple_nlp` started at ``(H0, t0)``; ``H`` kept in ``[-box, box]^2``."""
    return Instance(p=triple_params(features, o, sA, sides), x0=np.array([H0[0], H0[1], t0]),
                    lbx=np.array([-box, -box, 0.0]), ubx=np.array([box, box, T_MAX]))


def antiparallel_instance(one, two, x0, sA: float, t0: float = 0.0, delta: float = 1e-4) -> Instance:
    """An instance of :func:`antiparallel_nlp`: ``one`` takes finger 1, ``two`` fingers 2 and 3, which
    stay at least ``delta`` apart (when they meet, every epigraph row degenerates to 0 <= 0)."""
    p = np.array([*one.a, *one.e, *two.a, *two.e, 0.0, 0.0, sA, delta], dtype=float)
    return Instance(p=p, x0=np.array([*x0, t0]), lbx=np.array([one.lo, two.lo, two.lo, 0.0]),
                    ubx=np.array([one.hi, two.hi, two.hi, T_MAX]))
