"""Friction's ranked edge tuples are the true top K (issue 19 §1, issue 20 §3): the pruned ranking equals
the one of ``--exhaustive`` (Settings.exhaustive: every tuple certified to its own maximum, nothing pruned
by the K-th value), values within the ranking's certified tolerance, and every listed bracket is closed."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.friction import solver as friction_solver
from optigrip.formulations.settings import Settings
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem, random_convex_polygon, regular_polygon

TOL = friction_solver.RANK_RTOL


def _rows(result):
    return [(r.best_found, r.upper_bound) for r in result.extras.ranking]


def _same_top(problem, top: int = 4):
    pruned = solve_problem(problem, Settings(top=top, progress=None))
    full = solve_problem(problem, Settings(top=top, progress=None, exhaustive=True))
    assert pruned.ok and full.ok and pruned.check.agrees, (pruned.status, full.status)
    a, b = _rows(pruned), _rows(full)
    assert len(a) == len(b) > 0, (a, b)
    for lo, up in a + b:  # each listed value certified: its tuple's maximum lies in [lo, up], up - lo small
        assert lo <= up <= lo + 2 * TOL * abs(lo)
    for (x, _), (y, _) in zip(a, b):
        assert abs(x - y) <= 2 * TOL * max(abs(x), abs(y)), (a, b)
    assert pruned.check.details["ranking"]["certified"] and full.check.details["ranking"]["exhaustive"]
    return pruned, full


def _concave(rng, n: int):
    V = regular_polygon(n, phase=rng.uniform(0, 1)) * rng.uniform(0.9, 1.1, (n, 1))
    V[1] *= 0.6
    return V


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2))
@pytest.mark.parametrize("contacts,quality", [(2, "l1"), (2, "linf"), (3, "l1")])
def test_friction_top_k_equals_exhaustive(seed, contacts, quality):
    rng = np.random.default_rng([19, seed])
    for V in (random_convex_polygon(rng, int(rng.integers(5, 7))), _concave(rng, 6)):
        pruned, full = _same_top(make_problem("friction-grasp", V, contacts=contacts, quality=quality,
                                              friction=float(rng.uniform(0.3, 0.6))))
        assert pruned.check.details["ranking"]["tuples_certified"] <= full.check.details["ranking"]["tuples_certified"]


@pytest.mark.slow
def test_hexagon_demo_ranks_the_symmetric_copies_of_the_optimum():
    """The bundled hexagon: the optimum has six symmetric copies (rotations by 60°, mirror), so the true
    top 5 are all at its ε — the earlier list ranked copies at their best box centre (0.45831 ...)."""
    from tests.conftest import solve_file

    _, res = solve_file("friction-hexagon-three.yaml")
    eps = res.objective.value
    assert [r.rank for r in res.extras.ranking] == [1, 2, 3, 4, 5]
    assert all(abs(r.best_found - eps) <= TOL * eps for r in res.extras.ranking)
    assert res.extras.ranking[0].edges == res.extras.edges and res.check.details["ranking"]["certified"]
