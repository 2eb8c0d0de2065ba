"""The robust epigraph NLP (docs/theory.md §5, ``objective: robust``) for four primitive wrenches on fixed edges:
maximise the worst ε over the box ``±δ`` around every finger, a max-min over the two co-rotational
corners × the four tetrahedron faces, lifted by :func:`~optigrip.formulations.epigraph.lift`.

Variables: the fingers' centre fractions ``x`` (a fixed finger has ``lbx = ubx``; a free one keeps δ from
its edge's ends through its bounds).  Parameters: the four wrenches' ``dx, dy, z0, z1`` (torque ``z0 +
z1·x[owner]``), each finger's half-width ``h`` in fractions (δ/L, 0 when fixed) and the orientation ``s``.
"""
from __future__ import annotations

from functools import lru_cache

import casadi as ca

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.tetrahedron import faces

N_WRENCHES = 4


@lru_cache(maxsize=None)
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
