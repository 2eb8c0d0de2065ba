"""Contact regions (docs/theory.md §5, issue 21 part 3): the closed form on a rectangle, monotonicity in the level,
and every grip of the answer checked by an evaluator written here (qhull over rebuilt wrenches)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from optigrip.models.errors import InputError
from optigrip.pipeline import solve_problem
from tests.conftest import make_problem

RECT = [[0, 0], [4, 0], [4, 1], [0, 1]]  # w = 4, h = 1
HEX = [[0, 0], [3, 0], [4, 1.5], [3, 3], [0.5, 3.2], [-1, 1.5]]


def wrenches(V, G, lam, mu, edges, at):
    V = np.asarray(V, float)
    x, y = V[:, 0], V[:, 1]
    ccw = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0
    out = []
    for e, a in zip(edges, at):
        p0, p1 = V[e], V[(e + 1) % len(V)]
        t = (p1 - p0) / np.linalg.norm(p1 - p0)
        n = np.array([-t[1], t[0]]) * (1 if ccw else -1)
        p = p0 + a * (p1 - p0) - np.asarray(G, float)
        for d in ([n] if mu == 0 else [n + mu * t, n - mu * t]):
            out.append([d[0], d[1], lam * (p[0] * d[1] - p[1] * d[0])])
    return np.array(out)


def eps(W):
    try:
        return max(0.0, float(np.min(-ConvexHull(W).equations[:, -1])))
    except QhullError:
        return 0.0


def regions(r):
    return (np.array([f.extras.region_from for f in r.fingers]), np.array([f.extras.region_to for f in r.fingers]))


def rect(**keys):
    return make_problem("contact-regions", RECT, contacts=2, friction=0.5, edges=[0, 2], **keys)


def test_two_frictional_fingers_on_the_long_sides_tend_to_mu_h():
    r = solve_problem(rect(quality={"at_least": 1e-7}))
    assert r.ok
    assert r.objective.value == pytest.approx(0.5 * 1.0, rel=1e-4)  # ℓ → μ·h as t → 0
    lo, hi = regions(r)
    # aligned regions: the co-rotational corners misalign the fingers by ±ℓ, the friction cone's reach
    assert (lo[0] * 4) == pytest.approx(4 - hi[1] * 4, abs=1e-4)


def test_length_shrinks_with_the_level_and_vanishes_at_the_best_epsilon():
    p = rect()
    lam = 1.0 / p.polygon.radius_about(p.center)
    grid = np.linspace(0.3, 0.7, 9)  # the best ε of the long sides, by qhull on a grid (symmetric optimum)
    best = max(eps(wrenches(RECT, p.center, lam, 0.5, [0, 2], (a, b))) for a in grid for b in grid)
    values = [solve_problem(rect(quality={"fraction": f})).objective.value for f in (0.2, 0.5, 0.8)]
    assert values[0] > values[1] > values[2] > 0
    near = solve_problem(rect(quality={"at_least": best * (1 - 1e-4)}))
    assert near.extras.best_epsilon == pytest.approx(best, rel=1e-6)
    assert 0 <= near.objective.value < 1e-3
    assert solve_problem(rect(quality={"at_least": best * 1.01})).status == "infeasible"


@pytest.mark.parametrize("objective", ["min_length", "sum_length"])
def test_four_frictionless_regions_hold_everywhere_and_cannot_grow(objective):
    p = make_problem("contact-regions", HEX, contacts=4, friction=0, edges=[1, 2, 4, 5], objective=objective,
                     quality={"fraction": 0.5})
    r = solve_problem(p)
    assert r.ok and r.check.details["socp"] == pytest.approx(r.objective.value, rel=1e-5)
    lam = 1.0 / p.polygon.radius_about(p.center)
    t = r.extras.level
    lo, hi = regions(r)
    edges = [1, 2, 4, 5]
    rng = np.random.default_rng(0)
    inside = [eps(wrenches(HEX, p.center, lam, 0.0, edges, lo + rng.random(4) * (hi - lo))) for _ in range(100)]
    every = [eps(wrenches(HEX, p.center, lam, 0.0, edges, np.where(np.array(b, bool), hi, lo)))
             for b in itertools.product((0, 1), repeat=4)]
    assert min(inside) >= t * (1 - 1e-6) and min(every) >= t * (1 - 1e-6)
    assert min(every) == pytest.approx(t, rel=1e-4)  # the level is active: the regions are as long as they can be
    if objective == "min_length":
        lengths = [f.extras.length for f in r.fingers]
        assert max(lengths) == pytest.approx(min(lengths), rel=1e-9) == r.objective.value
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * 1.01  # 1 % longer everywhere: some grip drops below t
    grown = [eps(wrenches(HEX, p.center, lam, 0.0, edges, np.where(np.array(b, bool), mid + half, mid - half)))
             for b in itertools.product((0, 1), repeat=4)]
    assert min(grown) < t * (1 - 1e-6)


def test_search_ranks_the_assignments_of_a_rectangle():
    p = make_problem("contact-regions", RECT, contacts=2, friction=0.5)
    r = solve_problem(p)
    assert r.ok and r.extras.edges == (1, 3)
    ranked = r.extras.ranking
    assert [a.edges for a in ranked[:2]] == [(1, 3), (0, 2)]
    assert ranked[0].value >= ranked[1].value > 0
    assert r.search.candidates == 6


def test_bad_contact_regions_input():
    with pytest.raises(InputError, match="contacts"):
        make_problem("contact-regions", RECT, contacts=3, friction=0.5)
    with pytest.raises(InputError, match="quality"):
        make_problem("contact-regions", RECT, contacts=2, quality={"at_least": 0.1, "fraction": 0.5})
    with pytest.raises(InputError, match="friction"):
        make_problem("contact-regions", RECT, contacts=2, friction=0)
