"""``objective: robust`` with more than four primitive wrenches (3–4 frictional contacts, fixed edges): a
certified bracket from the branch and bound over centre boxes.  The value is the exact worst case of its
own box (qhull at all 2^k corners, rebuilt from the raw vertices), and no sampled centre's box beats the
bracket's upper end."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from optigrip.models.errors import InputError
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem
from tests.robust.test_robust_corners import ref_epsilon, ref_wrenches

HEX = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]
MU, DELTA = 0.3, 0.05


def grasp(edges, **keys):
    return make_problem("friction-grasp", HEX, contacts=len(edges), friction=MU,
                        fingers=[{"edge": e} for e in edges], **keys)


def box_worst(p, edges, centre, delta):
    lam = 1.0 / p.polygon.radius_about(p.center)
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in edges])
    h = delta / L
    return min(max(0.0, ref_epsilon(ref_wrenches(HEX, p.center, lam, MU, edges, centre + np.where(np.array(b, bool), h, -h)),
                                    per=2)) for b in itertools.product((0, 1), repeat=len(edges)))


def test_many_wrenches_need_fixed_edges():
    with pytest.raises(InputError, match="fingers"):
        solve_problem(make_problem("friction-grasp", HEX, contacts=3, friction=MU, objective="robust"))


@pytest.mark.slow
@pytest.mark.parametrize("edges", [(0, 2, 3, 5), (0, 2, 4)])
def test_bracket_holds_the_exact_worst_case_and_bounds_every_sampled_centre(edges):
    p = grasp(edges, objective="robust", placement_tolerance=DELTA)
    r = solve_problem(p)
    assert r.status == "optimal" and r.check.lower <= r.objective.value * (1 + 1e-12) and r.objective.value <= r.check.upper
    centre = np.array([f.at for f in r.fingers])
    assert box_worst(p, edges, centre, DELTA) == pytest.approx(r.objective.value, rel=1e-6)
    nominal = solve_problem(grasp(edges, placement_tolerance=0))
    assert r.objective.value <= nominal.objective.value * (1 + 1e-9)
    L = np.array([np.linalg.norm(np.subtract(HEX[(e + 1) % 6], HEX[e])) for e in edges])
    h = DELTA / L
    rng = np.random.default_rng(5)
    tries = [box_worst(p, edges, h + rng.random(len(edges)) * (1 - 2 * h), DELTA) for _ in range(12)]
    tries += [box_worst(p, edges, np.clip(centre + rng.normal(0, 0.01, len(edges)), h, 1 - h), DELTA) for _ in range(12)]
    assert max(tries) <= r.check.upper * (1 + 1e-9)
    if r.check.agrees:  # closed bracket: the grip is the certified robust optimum
        assert r.check.upper - r.check.lower <= 1e-6 * (1 + r.check.upper)
    else:  # an honest, open bracket, said so
        assert "did not close" in r.check.details["reason"]
