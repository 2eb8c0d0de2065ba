"""Every search's ranked top K is the true top K (issue 20 §3, issue 19 §1): the pruned search's ranking
equals the one of ``--exhaustive`` (Settings.exhaustive, which solves every candidate), values within
the agreement tolerance and as the same multiset.  The exhaustive route is the reference: it prunes nothing."""
from __future__ import annotations

import numpy as np
import pytest

from optigrip.formulations.agreement import agree
from optigrip.formulations.settings import Settings
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem, random_convex_polygon, regular_polygon

#: Issue 20 §3: a pentagon whose default semiclosure ranking listed rank 2 = 3.4309.
PENTAGON = [[0.8622236994650164, 0.28196995369711], [0.21200090139800307, 0.5440188905979993],
            [-0.7653843539952063, 0.3582595456502574], [-0.5644401443263959, -0.45951854927999314],
            [0.013416453573759401, -0.5566222447626206]]


def _values(result, objective=None) -> list[float]:
    out = []
    for row in result.extras.ranking:
        if hasattr(row, "total_force"):  # prehension
            v = row.max_force if objective == "max" else row.total_force
        else:
            v = row.value
        if v is not None:
            out.append(float(v))
    return out


def _same_top(problem, top: int = 5, objective=None, scale: float = 0.0):
    pruned = solve_problem(problem, Settings(top=top, progress=None))
    full = solve_problem(problem, Settings(top=top, progress=None, exhaustive=True))
    a, b = _values(pruned, objective), _values(full, objective)
    assert pruned.ok and full.ok and pruned.check.agrees
    assert len(a) == len(b), (a, b)
    assert all(agree(x, y, scale=scale) for x, y in zip(sorted(a), sorted(b))), (a, b)
    return pruned, full


@pytest.mark.slow
def test_semiclosure_pentagon_ranks_the_true_top_five():
    """Issue 20 §3: the ranking skipped better candidates a bound pruned (rank 2 was 3.4309); now it is
    --exhaustive's top 5, and its own certificate says the K-th value beats every discarded bound."""
    pruned, full = _same_top(make_problem("semiclosure", PENTAGON, objective="total"))
    assert len(_values(full)) == 5 and pruned.check.details["search"]["ranking"]["ranking_certified"]
    assert pruned.search.solved < full.search.solved  # still a pruned search


def _concave(rng, n: int, reflex: int):
    V = regular_polygon(n, phase=rng.uniform(0, 1)) * rng.uniform(0.9, 1.1, (n, 1))
    for k in range(reflex):
        V[(2 * k * n) // (2 * reflex) + 1] *= 0.6
    return V


def _polygons(seed: int):
    rng = np.random.default_rng([20, seed])
    return [("convex", random_convex_polygon(rng, int(rng.integers(5, 9)))),
            ("concave", _concave(rng, int(rng.integers(7, 10)), int(rng.integers(1, 3))))]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("objective", ["total", "max"])
def test_semiclosure_top_k_equals_exhaustive(seed, objective):
    for _, V in _polygons(seed):
        _same_top(make_problem("semiclosure", V, objective=objective))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_force_closure_top_k_equals_exhaustive(seed):
    for _, V in _polygons(seed):
        pruned, _ = _same_top(make_problem("force-closure", V))
        assert pruned.check.details["search"]["audit"]["ok"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("objective", ["total", "max"])
def test_prehension_top_k_equals_exhaustive(seed, objective):
    for _, V in _polygons(seed):
        G = np.mean(V, axis=0) + 0.05 * np.random.default_rng(seed).uniform(-1, 1, 2)
        p = make_problem("prehension", V, objective=objective, friction=0.5,
                         object={"center_of_mass": [float(G[0]), float(G[1])]})
        _same_top(p, objective=objective)
