"""The robust epigraph NLP (docs/theory.md §5, ``objective: robust``) for four primitive wrenches on fixed edges:
maximise the worst ε over the box ``±δ`` around every finger, a max-min over the two co-rotational
corners × the four tetrahedron faces, lifted by :func:`~optigrip.formulations.epigraph.lift`.

Variables: the fingers' centre fractions ``x`` (a fixed finger has ``lbx = ubx``; a free one keeps δ from
its edge's ends through its bounds).  Parameters: the four wrenches' ``dx, dy, z0, z1`` (torque ``z0 +
z1·x[owner]``), each finger's half-width ``h`` in fractions (δ/L, 0 when fixed) and the orientation ``s``.
"""
from __future__ import annotations

from functools import cache

import casadi as ca

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.tetrahedron import faces

N_WRENCHES = 4


@cache
def build(k: int) -> SymbolicNLP:
    """The structure for ``k`` fingers (4 frictionless, or 2 with friction: two wrenches each)."""
    per = N_WRENCHES // k
    x = ca.SX.sym("x", k)
    p = ca.SX.sym("p", 4 * N_WRENCHES + k + 1)
    h = p[4 * N_WRENCHES:4 * N_WRENCHES + k]
    s = p[4 * N_WRENCHES + k]

    def wrenches(at):
        return [ca.vertcat(p[4 * i], p[4 * i + 1], p[4 * i + 2] + p[4 * i + 3] * at[i // per])
                for i in range(N_WRENCHES)]

    pieces = [Ratio(num=s * f.signed_det, den=ca.norm_2(f.normal))
              for corner in (x - h, x + h) for f in faces(wrenches(corner))]
    names = [f"{n}[{i}]" for i in range(N_WRENCHES) for n in ("dx", "dy", "z0", "z1")]
    return lift(f"robust/{k}-fingers", x, p, pieces, sense="max", x_names=[f"x[{c}]" for c in range(k)],
                p_names=names + [f"h[{c}]" for c in range(k)] + ["orientation"], t_name="worst_epsilon")


#: Smoothing of ‖(n_m)_xy‖ so that its derivative exists at 0 (the wrenches' force parts are unit vectors).
NORM_EPS = 1e-9


@cache
def build_semiclosure() -> SymbolicNLP:
    """The robust semiclosure NLP (four frictionless fingers): minimise the worst total force F over the
    box ``±h``, i.e. ``max`` over both corners and the four faces of ``‖(n_m)_xy‖ / (s·D_m)`` (docs/theory.md §3's
    strict-closure formula at each corner), lifted with ``sense="min"``.  Same variables and parameters
    as :func:`build` with ``k = 4``.  A corner out of closure (``s·D_m ≤ 0``) violates its epigraph row."""
    k = N_WRENCHES
    x = ca.SX.sym("x", k)
    p = ca.SX.sym("p", 4 * N_WRENCHES + k + 1)
    h = p[4 * N_WRENCHES:4 * N_WRENCHES + k]
    s = p[4 * N_WRENCHES + k]

    def wrenches(at):
        return [ca.vertcat(p[4 * i], p[4 * i + 1], p[4 * i + 2] + p[4 * i + 3] * at[i]) for i in range(k)]

    pieces = [Ratio(num=ca.sqrt(f.normal[0] ** 2 + f.normal[1] ** 2 + NORM_EPS ** 2), den=s * f.signed_det)
              for corner in (x - h, x + h) for f in faces(wrenches(corner))]
    names = [f"{n}[{i}]" for i in range(N_WRENCHES) for n in ("dx", "dy", "z0", "z1")]
    return lift("robust/semiclosure-total", x, p, pieces, sense="min", x_names=[f"x[{c}]" for c in range(k)],
                p_names=names + [f"h[{c}]" for c in range(k)] + ["orientation"], t_name="worst_total_force")
