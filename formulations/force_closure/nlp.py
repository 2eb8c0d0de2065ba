"""Symbolic epigraph NLP of four frictionless fingers (docs/theory.md §3, §3.1): maximise the Ferrari–Canny L1 ε.

One structure serves every force-closure and fourth-finger instance: the variables are the four edge
fractions (a fixed finger gets ``lbx = ubx``) and the epigraph variable ``t``; everything that
describes the instance is a parameter.  Finger ``k``'s torque is ``tau0_k + at_k * tau1_k``
(polygon: :meth:`Polygon.torque_line`; raw wrench form: ``tau0`` = lower end of the range and
``tau1`` its width, or ``tau1 = 0`` for a fixed wrench).  With orientation ``s = ±1`` the pieces are
``s * (-1)^m det(others_m) / ||n_m||`` (tetrahedron faces), all positive exactly in force closure.

The NLP always sees O(1) numbers, whatever the part's size and ``λ``: torques enter divided by the
torque scale ``ℓ`` (the largest ``|τ|`` over the fraction boxes), ``λ`` as ``ζ = λℓ``, and the epigraph
variable is ``t = ε/κ`` with ``κ = min(1, ζ)``, an upper bound of ε (the hull must reach ``(0, 0, ε)``,
so ``ε ≤ max|λτ|``, and ``ε ≤ 1`` for unit forces).  Pieces are ``s det/ζ`` over ``‖n‖ κ/ζ``: ``det``
is linear in the torque row (``∝ ζ``) and ``‖n‖ ~ max(1, ζ)``.  :class:`~grip.Fingers` maps back.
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
GLOBAL_PARAMS = ("torque_weight_scaled", "epsilon_scale", "orientation")
N_PARAMS = N_FINGERS * len(FINGER_PARAMS) + len(GLOBAL_PARAMS)


def param_names() -> tuple[str, ...]:
    """Names of the entries of ``p`` (``dx[0], dy[0], tau0[0], tau1[0], dx[1], …``, then the globals).

    ``tau0``/``tau1`` are divided by the torque scale ``ℓ``; ``torque_weight_scaled`` is ``ζ = λℓ`` and
    ``epsilon_scale`` is ``κ = min(1, ζ)`` (the NLP's ``t`` is ``ε/κ``).
    """
    return tuple(f"{n}[{k}]" for k in range(N_FINGERS) for n in FINGER_PARAMS) + GLOBAL_PARAMS


@lru_cache(maxsize=1)
def epsilon_nlp() -> SymbolicNLP:
    """The symbolic max-min NLP (built once; the backend compiles it once per solver)."""
    at = ca.SX.sym("at", N_FINGERS)
    p = ca.SX.sym("p", N_PARAMS)
    per = len(FINGER_PARAMS)
    zeta, kappa, s = (p[N_FINGERS * per + j] for j in range(len(GLOBAL_PARAMS)))
    w = []
    for k in range(N_FINGERS):
        dx, dy, tau0, tau1 = (p[k * per + j] for j in range(per))
        w.append(wrench((dx, dy), tau0 + at[k] * tau1, zeta))
    pieces = [Ratio(num=s * face.signed_det / zeta, den=ca.norm_2(face.normal) * (kappa / zeta))
              for face in faces(w)]
    return lift(KEY, at, p, pieces, sense="max", x_names=[f"at[{k}]" for k in range(N_FINGERS)],
                p_names=param_names())
