"""``objective: robust`` for more than four primitive wrenches (friction-grasp with 3–4 contacts, fixed
edges): the certified bracket of :mod:`.bnb` and its grip, cross-checked by qhull at both corners of the
grip's box.  ``check.agrees`` only when the bracket's gap is within the agreement tolerance; otherwise the
honest bracket with ``agrees: false`` (the first-order box bound closes slowly at the max–min kink between
the two corners, so three contacts often stop at the node budget).
"""
from __future__ import annotations

import time

import numpy as np

from optigrip.formulations.agreement import BRACKET_RTOL, EPSILON_UNIT, agree
from optigrip.formulations.force_closure.verify import epsilon_qhull
from optigrip.formulations.friction.geometry import contact, make_grip
from optigrip.formulations.robust import corners
from optigrip.formulations.robust.bnb import robust_bracket
from optigrip.models.registry import objective_for
from optigrip.models.result import Check, Finger, Objective, Result, SearchStats, SolverInfo

#: Nodes the branch and bound may evaluate per solve (about 0.6 ms each on one core).
MAX_NODES = 12_000


def solve(problem, settings, decl, delta: float) -> Result:
    """The robust optimum's bracket on the problem's fixed edges (module docstring)."""
    t0 = time.perf_counter()
    poly, G = problem.polygon, problem.center
    name, sense = objective_for(problem.kind, "robust")
    edges = tuple(int(e) for e in decl.edges)
    grip = make_grip([contact(poly, e, decl.margin) for e in edges], decl.friction, decl.torque_weight, G)
    h = np.array([delta / poly.edge_length(e) for e in edges])
    br = robust_bracket(poly, G, edges, decl.friction, decl.torque_weight, grip, h, rtol=BRACKET_RTOL,
                        max_nodes=MAX_NODES)
    stats = SearchStats(1, 0, 1, 0, time.perf_counter() - t0, None, True)
    info = SolverInfo("branch-and-bound", br.status, br.nodes, time.perf_counter() - t0, 0)
    if br.lower is None:
        check = Check("robust branch and bound over centre boxes", None, br.status == "infeasible",
                      {"reason": f"no centre keeps closure with every contact anywhere within ±{delta:.6g}",
                       "nodes": br.nodes}, upper=br.upper)
        return Result(problem.name, problem.kind, "infeasible", Objective(name, sense, None), (), check, info,
                      search=stats)
    x = br.centre
    box = corners.Box(grip, x - h, x + h, "l1")
    exact = corners.worst_case(box)
    qh = min(max(0.0, epsilon_qhull(corners.wrenches(box, c))) for c in (box.lo, box.hi))
    closed = agree(br.lower, br.upper, BRACKET_RTOL, EPSILON_UNIT)
    agrees = bool(closed and agree(qh, exact.value, BRACKET_RTOL, EPSILON_UNIT)
                  and agree(exact.value, br.lower, BRACKET_RTOL, EPSILON_UNIT))
    details = {"gap": br.upper - br.lower, "nodes": br.nodes, "status": br.status, "worst_corner": exact.side,
               "worst_case_exact": exact.value, "worst_case_qhull": qh, "tolerance": delta,
               "proof": "corner theorem: a centre's worst ε is at its box's two co-rotational corners; the upper "
                        "end bounds every centre box by friction-grasp's box bound of ε at both shifted boxes"}
    if not closed:
        details["reason"] = (f"the bracket [{br.lower:.8g}, {br.upper:.8g}] did not close within the node budget "
                             f"({br.nodes} nodes): the grip is certified only to that gap")
    fingers = []
    for e, a in zip(edges, x):
        pt, d = poly.point(e, a), poly.inward_normal(e)
        tau = float((pt - G)[0] * d[1] - (pt - G)[1] * d[0])
        fingers.append(Finger(int(e), None, float(a), tuple(pt), tuple(d), tau, None))
    check = Check("robust branch and bound over centre boxes + corners (candidate normals, qhull)", br.upper,
                  agrees, details, lower=br.lower, upper=br.upper)
    return Result(problem.name, problem.kind, "optimal", Objective(name, sense, exact.value, bound=br.upper),
                  tuple(fingers), check, info, search=stats)
