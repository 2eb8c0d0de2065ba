"""Symbolic epigraph NLP of four frictionless fingers (SPEC §3, §3.1): maximise the Ferrari–Canny L1 ε.

One structure serves every force-closure and fourth-finger instance: the variables are the four edge
fractions (a fixed finger gets ``lbx = ubx``) and the epigraph variable ``t``; everything that
describes the instance is a parameter.  Finger ``k``'s torque is ``tau0_k + at_k * tau1_k``
(polygon: :meth:`Polygon.torque_line`; raw wrench form: ``tau0`` = lower end of the range and
``tau1`` its width, or ``tau1 = 0`` for a fixed wrench).  With orientation ``s = ±1`` the pieces are
``s * (-1)^m det(others_m) / ||n_m||`` (tetrahedron faces), all positive exactly in force closure.
"""
from __future__ import annotations

from functools import lru_cache

import casadi as ca

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.tetrahedron import faces, wrench

KEY = "force-closure/4-edge-fingers"
N_FINGERS = 4
#: Per-finger parameters, in order, followed by the global ones.
FINGER_PARAMS = ("dx", "dy", "tau0", "tau1")
GLOBAL_PARAMS = ("torque_weight", "orientation")
N_PARAMS = N_FINGERS * len(FINGER_PARAMS) + len(GLOBAL_PARAMS)


def param_names() -> tuple[str, ...]:
    """Names of the entries of ``p`` (``dx[0], dy[0], tau0[0], tau1[0], dx[1], …, torque_weight, orientation``)."""
    return tuple(f"{n}[{k}]" for k in range(N_FINGERS) for n in FINGER_PARAMS) + GLOBAL_PARAMS


@lru_cache(maxsize=1)
def epsilon_nlp() -> SymbolicNLP:
    """The symbolic max-min NLP (built once; the backend compiles it once per solver)."""
    at = ca.SX.sym("at", N_FINGERS)
    p = ca.SX.sym("p", N_PARAMS)
    per = len(FINGER_PARAMS)
    lam, s = p[N_FINGERS * per], p[N_FINGERS * per + 1]
    w = []
    for k in range(N_FINGERS):
        dx, dy, tau0, tau1 = (p[k * per + j] for j in range(per))
        w.append(wrench((dx, dy), tau0 + at[k] * tau1, lam))
    pieces = [Ratio(num=s * face.signed_det, den=ca.norm_2(face.normal)) for face in faces(w)]
    return lift(KEY, at, p, pieces, sense="max", x_names=[f"at[{k}]" for k in range(N_FINGERS)],
                p_names=param_names())
