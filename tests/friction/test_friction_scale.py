"""Friction grasps on valid input that failed (issue 20 §4): the jaw limit at every scale, and μ = 0.

References: the same part at scale 1 (ε with ``torque_weight: auto`` = 1/ρ is invariant under scaling:
forces are unit vectors, torques scale with the part and λ with its inverse), and at μ = 0 the
``force-closure`` family's own solve (Proposition 3, bounds and its certificate: no shared code path).
"""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.agreement import BRACKET_RTOL, agree
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem

QUAD = np.array([[0, 0], [1, 0], [1.2, 0.8], [0.1, 1.0]])


def _jaw(scale: float):
    return solve_problem(make_problem("friction-grasp", (QUAD * scale).tolist(), contacts=2, friction=0.5,
                                      max_width=0.9 * scale, fingers=[{"edge": 0}, {"edge": 2}]))


def test_jaw_limit_on_a_small_part():
    r = _jaw(0.01)
    assert r.status == "optimal" and r.check.agrees
    lo, up = r.check.lower, r.check.upper
    assert lo <= up and up - lo <= BRACKET_RTOL * lo
    width = np.linalg.norm(np.subtract(r.fingers[0].point, r.fingers[1].point))
    assert width <= 0.9 * 0.01 * (1 + 1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("scale", [0.2, 0.01])
def test_jaw_limit_fixed_edges_scale_invariant(scale):
    ref, r = _jaw(1.0), _jaw(scale)
    assert ref.check.agrees and r.status == "optimal" and r.check.agrees
    assert agree(r.objective.value, ref.objective.value, BRACKET_RTOL)


@pytest.mark.slow
@pytest.mark.parametrize("scale", [0.5, 1e4, 0.2, 0.01, 1e-4])
def test_jaw_search_epsilon_is_scale_invariant(scale):
    def solve(s):
        return solve_problem(make_problem("friction-grasp", (QUAD * s).tolist(), contacts=2, friction=0.5,
                                          max_width=0.9 * s))
    ref, r = solve(1.0), solve(scale)
    assert ref.check.agrees and r.status == "optimal" and r.check.agrees
    assert r.check.lower <= r.check.upper
    assert agree(r.objective.value, ref.objective.value, BRACKET_RTOL)


@pytest.mark.slow
def test_mu_zero_four_contacts_search_is_force_closure():
    sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    fr = solve_problem(make_problem("friction-grasp", sq, contacts=4, friction=0.0))
    fc = solve_problem(make_problem("force-closure", sq))
    assert fr.status == fc.status == "optimal" and fr.check.agrees and fc.check.agrees
    assert agree(fr.objective.value, fc.objective.value, 1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hexagon", "l-plate", "triangle", "pentagon"])
def test_mu_zero_four_contacts_searches_match_force_closure(name):
    from tests.conftest import HEXAGON, L_PLATE, TRIANGLE, regular_polygon

    verts = {"hexagon": HEXAGON, "l-plate": L_PLATE, "triangle": TRIANGLE,
             "pentagon": regular_polygon(5).tolist()}[name]
    fr = solve_problem(make_problem("friction-grasp", verts, contacts=4, friction=0.0))
    fc = solve_problem(make_problem("force-closure", verts))
    assert fr.status == fc.status == "optimal" and fr.check.agrees and fc.check.agrees
    assert agree(fr.objective.value, fc.objective.value, 1e-6)
