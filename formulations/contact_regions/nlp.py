"""Symbolic NLP of contact regions (docs/theory.md §5) for four primitive wrenches on fixed edges.

Variables: the regions' low ends ``a`` and high ends ``b`` (fractions, one per contact) and the epigraph
variable.  ``min_length`` maximises the shortest region, ``min_c L_c (b_c − a_c)``, through the project's
epigraph :func:`~optigrip.formulations.epigraph.lift`; ``sum_length`` their total.  By the corner theorem
the whole box ``[a, b]`` has ε ≥ t iff both corners do: ``s·D_m(corner) − t·‖n_m(corner)‖ ≥ 0`` for the
four faces of the wrench tetrahedron at each corner (orientation ``s``), plus ``b ≥ a``.

Parameters, in order: the four wrenches' force parts ``dx, dy`` and weighted torque lines ``z0, z1``
(torque ``z0 + z1·a[owner]``), the contacts' lengths over the largest (``L``), the level ``t`` and ``s``.
"""
from __future__ import annotations

from functools import cache

import casadi as ca

from optigrip.formulations.epigraph import Ratio, SymbolicNLP, lift
from optigrip.formulations.tetrahedron import faces

N_WRENCHES = 4


def param_names(k: int) -> tuple[str, ...]:
    per = tuple(f"{n}[{i}]" for i in range(N_WRENCHES) for n in ("dx", "dy", "z0", "z1"))
    return per + tuple(f"L[{c}]" for c in range(k)) + ("level", "orientation")


@cache
def build(k: int, objective: str) -> SymbolicNLP:
    """The structure for ``k`` contacts (2: frictional, two wrenches each; 4: frictionless) and objective."""
    per = N_WRENCHES // k
    a, b = ca.SX.sym("a", k), ca.SX.sym("b", k)
    p = ca.SX.sym("p", 4 * N_WRENCHES + k + 2)
    L = p[4 * N_WRENCHES:4 * N_WRENCHES + k]
    level, s = p[4 * N_WRENCHES + k], p[4 * N_WRENCHES + k + 1]

    def wrenches(at):
        out = []
        for i in range(N_WRENCHES):
            dx, dy, z0, z1 = (p[4 * i + j] for j in range(4))
            out.append(ca.vertcat(dx, dy, z0 + z1 * at[i // per]))
        return out

    rows = [s * f.signed_det - level * ca.norm_2(f.normal) for corner in (a, b) for f in faces(wrenches(corner))]
    rows += [b[c] - a[c] for c in range(k)]
    if objective == "min_length":
        pieces = [Ratio(num=L[c] * (b[c] - a[c]), den=ca.SX(1)) for c in range(k)]
    else:
        pieces = [Ratio(num=ca.dot(L, b - a), den=ca.SX(1))]
    names = [f"face[{m}]@{end}" for end in ("low", "high") for m in range(4)] + [f"order[{c}]" for c in range(k)]
    return lift(f"contact-regions/{k}-contacts/{objective}", ca.vertcat(a, b), p, pieces, sense="max",
                x_names=[f"a[{c}]" for c in range(k)] + [f"b[{c}]" for c in range(k)], p_names=param_names(k),
                extra_g=rows, extra_lbg=[0.0] * len(rows), extra_ubg=[float("inf")] * len(rows),
                extra_names=names, t_name="length")
