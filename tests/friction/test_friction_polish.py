"""The NLP polish never reports worse than the certified incumbent (issue 20 §4): a parallel-jaw L∞ grip
whose best box centre lies at a corner, where the facet-row NLP started there falls to a flat grip (ε = 0)."""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from optigrip.formulations.friction.geometry import contact, epsilon_qhull, make_grip
from optigrip.formulations.friction.spec import torque_weight
from tests.conftest import make_problem, solved

#: Issue 20 §4 (truth engineer): reported ``failed`` although the branch and bound had ε = 0.0422.
JAW_PART = [[-0.6297639913631724, 0.44890995420076113], [-0.7910840539859818, 0.3319767999934508],
            [-0.023436513663343577, -0.5994139341124554], [0.8573285455599813, -0.2582769417480023]]


def _qhull_grid_max(problem, n: int = 41) -> float:
    """The best ε by qhull over an n×n grid of fractions on every edge pair (an independent lower bound)."""
    spec, poly, g = problem.spec, problem.polygon, problem.center
    lam, mu = torque_weight(spec, poly, g), float(spec.friction)
    grid = np.linspace(0.0, 1.0, n)
    best = 0.0
    for e in combinations(range(poly.n), 2):
        grip = make_grip([contact(poly, j, spec.margin) for j in e], mu, lam, g)
        for a in grid:
            for b in grid:
                best = max(best, epsilon_qhull(grip.wrenches(np.array([a, b])), spec.quality, grip.per))
    return best


@pytest.mark.slow
def test_parallel_jaw_linf_corner_optimum_is_not_failed():
    keys = dict(contacts=2, friction=0.2, quality="linf")
    res = solved("friction-grasp", JAW_PART, **keys)
    assert res.ok and res.check.agrees, (res.status, res.check.details)
    ref = _qhull_grid_max(make_problem("friction-grasp", JAW_PART, **keys))
    assert ref > 0.04  # the grip exists (the ε = 0.0422)
    eps, upper = res.objective.value, res.extras.bracket.upper
    assert eps >= ref * (1 - 1e-6) and ref <= upper * (1 + 1e-9)
    assert upper - eps <= 1e-6 * eps
