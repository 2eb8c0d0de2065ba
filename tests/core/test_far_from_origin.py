"""Correct answers far from the origin agree with their checks (issue 20 §4): every comparison uses the
input's own round-off, and every independent re-derivation works in a frame at the part.

References: the same part at the origin (a different set of numbers, solved independently), the closed
values √2 (regular octagon's semiclosure, the through-G closed form) and 1.3 (the trapezoid of issue 20).
"""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.agreement import agree
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem, regular_polygon

TRAPEZOID = np.array([[0, 0], [8, 0], [5, 2], [3, 2]], float)
HEX_CONCAVE = np.array([[0, 0], [3, 0], [3, 2], [1.5, 1.0], [0, 2], [-0.5, 1]], float)


def _turned(points, angle, offset):
    c, s = np.cos(angle), np.sin(angle)
    return np.asarray(points, float) @ np.array([[c, s], [-s, c]]) + offset


def test_prehension_trapezoid_turned_and_moved():
    V, G = _turned(TRAPEZOID, 1.1, 8e4), _turned([[2.2, 1.3]], 1.1, 8e4)[0]
    r = solve_problem(make_problem("prehension", V.tolist(), object={"center_of_mass": G.tolist()}, friction=1))
    assert r.status == "optimal" and r.check.agrees, r.check.details
    assert agree(r.objective.value, 1.3)
    assert r.check.details["search"]["verified"] is True


def test_octagon_semiclosure_moved_by_4e8():
    r = solve_problem(make_problem("semiclosure", (regular_polygon(8, 1.0, 0.0) + 4e8).tolist()))
    assert r.status == "optimal" and r.check.agrees
    assert agree(r.objective.value, np.sqrt(2.0))
    stages = r.check.details["search"]["pruned_by_stage"]
    assert all(s["violations"] == 0 for s in stages.values())


@pytest.mark.parametrize("objective", ["max", "total"])
def test_concave_hexagon_semiclosure_moved_by_1e8_sizes(objective):
    home = solve_problem(make_problem("semiclosure", HEX_CONCAVE.tolist(), objective=objective))
    far = solve_problem(make_problem("semiclosure", (HEX_CONCAVE + 3.5e8).tolist(), objective=objective))
    assert home.check.agrees and far.status == "optimal" and far.check.agrees
    assert agree(far.objective.value, home.objective.value)


#: A jaw whose best grip only touches closure (sup ε = 0 at μ = 0.2): the branch and bound ground through
#: its node budget (33 s CPU at the origin, fast at 1e4 sizes: round-off decided); with the closure floor
#: as a settling level it is proven in a few rounds wherever the part is.
MARGINAL_QUAD = [[-0.007822588385126967, 1.281400039867782], [-1.1273591741653632, 0.5456272161561919],
                 [-1.2365960185243117, -0.15672884369793005], [1.1872182889733474, -0.3887912467636003]]


@pytest.mark.slow
@pytest.mark.parametrize("sizes", [0.0, 1e4, 1e8])
def test_marginal_linf_jaw_is_proven_wherever_the_part_is(sizes):
    q = np.array(MARGINAL_QUAD)
    size = float(np.ptp(q, axis=0).max())
    r = solve_problem(make_problem("friction-grasp", (q + sizes * size).tolist(), contacts=2, friction=0.2,
                                   quality="linf"))
    assert r.status == "infeasible" and r.check.agrees
    assert r.solver.solves == 0 and r.check.upper <= 1e-9


@pytest.mark.slow
def test_linf_jaw_moved_by_1e4_sizes_equals_the_origin():
    q = np.array([[0, 0], [1, 0], [1.2, 0.8], [0.1, 1.0]])
    home, far = (solve_problem(make_problem("friction-grasp", (q + off).tolist(), contacts=2, friction=0.5,
                                            quality="linf")) for off in (0.0, 1.2e4))
    assert home.check.agrees and far.status == "optimal" and far.check.agrees
    assert agree(far.objective.value, home.objective.value, 1e-6)
